"""Transports only move bytes: a pseudo-terminal and a loopback TCP socket."""
from __future__ import annotations

import errno
import os
import socket
import termios
import tty
from pathlib import Path

BUSY_MESSAGE = b"~ERR busy: another client is connected to this rhino-gym line\r\n"
READ_SIZE = 16 << 10  # bytes taken from one client in one read
SEND_BUFFER = 64 << 10  # kernel bytes held for a client (no autotuning to megabytes for one
# that never reads; the server's own queue is bounded as well)


class PtyPort:
    """A pseudo-terminal whose slave end is the serial port clients open.

    The slave is put in raw mode at once (no echo, CR passed unchanged) and the
    server keeps it open, so a client that closes and reopens the port finds
    the line, and the controller, as it left them.
    """

    finished_sending = False  # the line never closes (see TcpClient)

    def __init__(self, link: str | Path | None = None) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave, termios.TCSANOW)
        attributes = termios.tcgetattr(self._slave)
        attributes[3] &= ~(termios.ECHO | termios.ECHONL | termios.ICANON)
        termios.tcsetattr(self._slave, termios.TCSANOW, attributes)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self._slave)
        self.link = Path(link) if link else None
        if self.link:
            if self.link.is_symlink() or self.link.exists():
                self.link.unlink()
            self.link.symlink_to(self.path)

    @property
    def name(self) -> str:
        return str(self.link) if self.link else self.path

    def fileno(self) -> int:
        return self.master

    def read(self, size: int = READ_SIZE) -> bytes:
        try:
            return os.read(self.master, size)
        except BlockingIOError:
            return b""
        except OSError as exc:  # EIO would mean no slave is open; ours always is
            if exc.errno == errno.EIO:
                return b""
            raise

    def write(self, data: bytes) -> int:
        try:
            return os.write(self.master, data)
        except BlockingIOError:
            return 0

    def close(self) -> None:
        if self.link and self.link.is_symlink():
            self.link.unlink()
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass


class TcpListener:
    """A listening socket, loopback by default: `serial_for_url("socket://127.0.0.1:PORT")`."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((host, port))
        self.sock.listen(64)  # a burst of connects must not overflow the backlog (1 s retries)
        self.sock.setblocking(False)
        self.host, self.port = self.sock.getsockname()[:2]

    @property
    def url(self) -> str:
        return f"socket://{self.host}:{self.port}"

    def fileno(self) -> int:
        return self.sock.fileno()

    def accept(self) -> "TcpClient | None":
        try:
            conn, _ = self.sock.accept()
        except OSError:  # none waiting, or out of descriptors: the loop goes on either way
            return None
        conn.setblocking(False)
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        # a peer that vanished without a FIN frees the one TCP slot after about 25 s
        conn.setsockopt(socket.SOL_SOCKET, socket.SO_KEEPALIVE, 1)
        for option, value in (("TCP_KEEPIDLE", 10), ("TCP_KEEPINTVL", 5), ("TCP_KEEPCNT", 3)):
            if hasattr(socket, option):
                conn.setsockopt(socket.IPPROTO_TCP, getattr(socket, option), value)
        conn.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)
        return TcpClient(conn)

    def close(self) -> None:
        self.sock.close()


class TcpClient:
    def __init__(self, conn: socket.socket) -> None:
        self.conn = conn
        self.finished_sending = False  # the peer shut its side (EOF): it may still read replies

    def fileno(self) -> int:
        return self.conn.fileno()

    def read(self, size: int = READ_SIZE) -> bytes | None:
        """Bytes, b"" if none yet (or none ever again: see `finished_sending`), None once the
        connection is broken (reset)."""
        try:
            data = self.conn.recv(size)
        except BlockingIOError:
            return b""
        except OSError:
            return None
        if not data:
            self.finished_sending = True  # a half-close: its replies are still owed
        return data

    def has_gone(self) -> bool:
        """Whether the peer closed or broke the connection, read without taking its bytes."""
        if self.finished_sending:
            return True
        try:
            return self.conn.recv(1, socket.MSG_PEEK) == b""
        except BlockingIOError:
            return False
        except OSError:
            return True

    def write(self, data: bytes) -> int:
        try:
            return self.conn.send(data)
        except BlockingIOError:
            return 0
        except OSError:
            return len(data)  # gone: drop what it would not take

    def refuse(self) -> None:
        """Say the line is busy, then close with a FIN (what it sent is read first, so the
        close is not a reset that could discard the message before the client reads it)."""
        try:
            self.conn.send(BUSY_MESSAGE)  # a fresh socket's buffer takes 64 bytes at once
            self.conn.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        self.read(1 << 16)
        self.close()

    def close(self) -> None:
        try:
            self.conn.close()
        except OSError:
            pass
