"""One tmux control-mode client (``tmux -C``) that the benchmarks send their commands
through: key presses and screen reads without starting a tmux process for each.

Polling the screen with ``tmux capture-pane`` processes every few milliseconds, as
bench_tui.py did, keeps most of one of this machine's two cores busy starting processes,
and so slows the app being measured. Here each command is a line written to one client
and its answer the block between ``%begin`` and ``%end`` (or ``%error``) that tmux sends
back, in order. The pane's output is not sent to this client (``no-output``), and the
window keeps the size it was made with (``window-size manual``).
"""
from __future__ import annotations

import subprocess


class ControlError(RuntimeError):
    """tmux answered a command with %error, or the client went away."""


class ControlClient:
    def __init__(self, sock: str, session: str) -> None:
        subprocess.run(["tmux", "-L", sock, "set-option", "-t", session, "window-size",
                        "manual"], capture_output=True, check=False)
        self._proc = subprocess.Popen(
            ["tmux", "-L", sock, "-C", "attach-session", "-t", session],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self._answer()  # attach-session's own block
        self.command("refresh-client -f no-output")

    def _answer(self) -> list[str]:
        out = self._proc.stdout
        lines: list[str] = []
        inside = False
        while True:
            raw = out.readline()
            if not raw:
                raise ControlError("the tmux control client ended")
            line = raw.decode(errors="replace").rstrip("\r\n")
            if not inside:
                inside = line.startswith("%begin ")  # notifications outside blocks: skipped
                continue
            if line.startswith(("%end ", "%error ")):
                if line.startswith("%error "):
                    raise ControlError("; ".join(lines) or line)
                return lines
            lines.append(line)

    def command(self, line: str) -> list[str]:
        """Run one tmux command; its output lines."""
        self._proc.stdin.write(line.encode() + b"\n")
        self._proc.stdin.flush()
        return self._answer()

    def screen(self) -> str:
        return "\n".join(self.command("capture-pane -p"))

    def close(self) -> None:
        try:
            self._proc.stdin.close()
        except OSError:
            pass
        try:
            self._proc.wait(5)
        except subprocess.TimeoutExpired:
            self._proc.kill()
