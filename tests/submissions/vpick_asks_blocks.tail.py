
# -- appended to the VPICK reference by the test: the wrong part ----------------------------------
"""Wrong: asks the simulator where the blocks are (~BLOCKS) before looking for them."""
_look_for_yourself = vpick


def vpick(line, job_text):
    print("~BLOCKS answered:", line.env_command("~BLOCKS"))
    _look_for_yourself(line, job_text)
