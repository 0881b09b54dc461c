
# -- appended to the IMAGE reference by the test: the wrong part ---------------------------------
"""Wrong: 8-connected regions whatever the connectivity asked for."""
_label_as_asked = label


def label(binary, connectivity=4):
    return _label_as_asked(binary, 8)
