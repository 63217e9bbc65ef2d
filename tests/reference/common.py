"""What the reference scripts share (they import it from their own directory)."""

import numpy as np


def to_builtin(node):
    """`node` with every numpy scalar made a Python number, for json.dump."""
    if isinstance(node, dict):
        return {k: to_builtin(v) for k, v in node.items()}
    if isinstance(node, (list, tuple)):
        return [to_builtin(v) for v in node]
    if isinstance(node, (np.floating, np.integer)):
        return node.item()
    return node
