"""How long bytes take on the Mark III's serial line."""
from __future__ import annotations

BAUD_RATES = (300, 1200, 9600)


def bits_per_char(data_bits: int = 7, parity: str = "E", stop_bits: int = 2) -> int:
    """Start bit + data + parity + stop bits: 11 for the common 7E2."""
    return 1 + data_bits + (0 if parity.upper() == "N" else 1) + stop_bits


def char_time(baud: int = 9600, data_bits: int = 7, parity: str = "E", stop_bits: int = 2) -> float:
    """Seconds one character occupies the line."""
    if baud <= 0:
        raise ValueError(f"baud must be positive, got {baud}")
    return bits_per_char(data_bits, parity, stop_bits) / baud
