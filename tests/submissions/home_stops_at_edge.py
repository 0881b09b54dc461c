"""Wrong: stops each motor as soon as its switch closes, at the window's edge, not its centre."""
import rhino_gym.projects.home.solution as reference


def _stop_at_first_closure(axis, position, closed, error):
    if axis.phase == "search" and closed:
        axis.phase = "done"
        return 0
    if axis.phase == "done":
        return 0
    return _original(axis, position, closed, error)


_original = reference._step_move
reference._step_move = _stop_at_first_closure


def home(line):
    return reference.home(line)
