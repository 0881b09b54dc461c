"""rhino-gym: the Rhino XR-3 lab of Schilling and White (1990) on PyBullet and Gymnasium.

Importing the package registers the environments (see rhino_gym.registration).
"""
from rhino_gym.registration import register_envs

__version__ = "0.1.0"

register_envs()
