"""Serial transports and the server: any program drives the simulated controller."""
from rhino_gym.serial.device import SimDevice
from rhino_gym.serial.server import Server, serve_in_thread

__all__ = ["SimDevice", "Server", "serve_in_thread"]
