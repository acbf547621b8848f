"""Cross-model validation: the paper's experiment with MuJoCo and Exudyn standing in for the prototype."""
