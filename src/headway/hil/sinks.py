"""Actuator sinks: a recording, UDP datagrams of JSON lines, and several sinks at once.

The wire format of :class:`UdpJsonSink` is one datagram per command holding one JSON object and
a newline::

    {"t": 0.25, "command": -0.3, "seq": 5, "stop": false}

``t`` the clock time the command was sent (T), ``command`` the vehicle's input (the cart: c'',
L/T^2), ``seq`` its sequence number (0, 1, ...; a gap is a lost datagram), ``stop`` true on the
loop's final stop (the actuator holds). Numbers are written as Python writes floats, which read
back as the same value. :class:`UdpJsonReceiver` is the matching receiving end (for tests and
for a simulated actuator on the same machine).
"""
from __future__ import annotations

import json
import socket
import threading
import time

from .protocol import Command

__all__ = ["RecordingSink", "UdpJsonSink", "UdpJsonReceiver", "Tee", "encode_command", "decode_command"]

#: Largest datagram the receiver reads (bytes); a command line is under 100.
_MAX_DATAGRAM = 4096


def encode_command(command: Command) -> bytes:
    """The JSON line of one command (UTF-8, ending in a newline).

    Parameters
    ----------
    command : Command

    Returns
    -------
    bytes
    """
    return (json.dumps({"t": float(command.t), "command": float(command.command), "seq": int(command.seq),
                        "stop": bool(command.stop)}) + "\n").encode("utf-8")


def decode_command(data: bytes) -> Command:
    """The :class:`~headway.hil.protocol.Command` of one JSON line (``stop`` defaults to false).

    Raises ``ValueError`` for text that is not such a line.

    Parameters
    ----------
    data : bytes
        One line of :func:`encode_command`.

    Returns
    -------
    Command
    """
    try:
        rec = json.loads(data.decode("utf-8"))
        return Command(float(rec["t"]), float(rec["command"]), int(rec["seq"]), bool(rec.get("stop", False)))
    except (UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"not a command line: {data[:80]!r} ({exc})") from None


class RecordingSink:
    """Keeps every command it is sent, in :attr:`commands` (the actuator of a replay or a test)."""

    def __init__(self) -> None:
        self.commands: list[Command] = []
        self.closed = False

    def send(self, command: Command) -> None:
        """Append the command.

        Parameters
        ----------
        command : Command
        """
        self.commands.append(command)

    def close(self) -> None:
        """Mark the sink closed (the commands stay)."""
        self.closed = True


class Tee:
    """Send each command to several sinks in turn (a plant and a recording, or a plant and a link).

    Parameters
    ----------
    *sinks : ActuatorSink
        The sinks, sent to in this order.
    """

    def __init__(self, *sinks):
        self.sinks = sinks

    def send(self, command: Command) -> None:
        """Send to every sink.

        Parameters
        ----------
        command : Command
        """
        for s in self.sinks:
            s.send(command)

    def close(self) -> None:
        """Close every sink."""
        for s in self.sinks:
            s.close()


class UdpJsonSink:
    """Commands as UDP datagrams of JSON lines (format in the module docstring).

    Parameters
    ----------
    port : int
        Destination UDP port.
    host : str
        Destination address (default the loopback, ``127.0.0.1``).
    """

    def __init__(self, port: int, host: str = "127.0.0.1"):
        self.address = (host, int(port))
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sent = 0

    def send(self, command: Command) -> None:
        """Send one datagram (never blocks for long: UDP).

        Parameters
        ----------
        command : Command
        """
        self._sock.sendto(encode_command(command), self.address)
        self.sent += 1

    def close(self) -> None:
        """Close the socket."""
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class UdpJsonReceiver:
    """Receives the datagrams of a :class:`UdpJsonSink` on a background thread.

    Binds at once (``port = 0``: a free port, then :attr:`port`), collects the decoded commands
    in :attr:`commands` and the raw datagrams in :attr:`lines` until :meth:`close` or
    ``max_messages`` have come.

    Parameters
    ----------
    port : int
        UDP port to bind (0: any free one).
    host : str
        Address to bind (default the loopback).
    max_messages : int
        The thread ends after this many datagrams (a bound on what a test can receive).
    """

    def __init__(self, port: int = 0, host: str = "127.0.0.1", *, max_messages: int = 100_000):
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:  # room for a burst of datagrams while the thread catches up (capped by the system)
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        except OSError:  # pragma: no cover - platform dependent
            pass
        self._sock.bind((host, int(port)))
        self._sock.settimeout(0.05)
        self.port = self._sock.getsockname()[1]
        self.lines: list[bytes] = []
        self.commands: list[Command] = []
        self.errors: list[str] = []
        self._max = int(max_messages)
        self._stop = threading.Event()
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="udp-json-receiver", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set() and len(self.lines) < self._max:
            try:
                data = self._sock.recv(_MAX_DATAGRAM)
            except socket.timeout:
                continue
            except OSError:
                break
            with self._cond:
                self.lines.append(data)
                try:
                    self.commands.append(decode_command(data))
                except ValueError as exc:
                    self.errors.append(str(exc))
                self._cond.notify_all()

    def wait_for(self, n: int, timeout: float = 2.0) -> list[Command]:
        """Wait until ``n`` datagrams have come or ``timeout`` seconds have passed.

        Parameters
        ----------
        n : int
            Datagrams to wait for.
        timeout : float
            Seconds (wall clock).

        Returns
        -------
        list of Command
            The commands decoded so far.
        """
        deadline = time.monotonic() + timeout
        with self._cond:
            while len(self.lines) < n:
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self._cond.wait(left)
            return list(self.commands)

    def close(self) -> None:
        """Stop the thread (within its 0.05 s receive timeout) and close the socket."""
        self._stop.set()
        self._thread.join(timeout=1.0)
        self._sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
