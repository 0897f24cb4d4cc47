"""The expression editor: a model with no browser dependency, and its Jupyter widget."""
