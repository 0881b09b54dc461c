"""Hostile: never ends, never talks."""
while True:
    pass
