"""The PyBullet side: the workcell world, the servo loop, and the URDF builder."""
from rhino_gym.sim.servo import ServoLoop
from rhino_gym.sim.world import TIME_STEP, BlockState, World, urdf_path

__all__ = ["World", "ServoLoop", "BlockState", "TIME_STEP", "urdf_path"]
