"""The error of a WGSL source that does not compile, or of a field file that cannot be a field."""

from __future__ import annotations

from ..errors import LatticeError


class ShaderError(LatticeError, ValueError):
    """A WGSL source that does not compile: `file`, `line` and `column` (1-based, None where naga
    gave no place), naga's `message`, and the source line it points at where that helps (a field
    file's: the user's own)."""

    def __init__(self, file: str, line: int | None, column: int | None, message: str, text: str = ""):
        self.file, self.line, self.column, self.message, self.text = file, line, column, message, text
        where = file + "".join(f":{n}" for n in (line, column) if n is not None)
        super().__init__(f"{where}: {message}" + (f": {text.strip()}" if text.strip() else ""))
