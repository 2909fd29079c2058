"""Status codes of the C library and the exception that carries them."""

import ctypes
import enum

from ._library import c_char_p, c_int, declare

_strerror = declare("ms_strerror", c_char_p, c_int)
_status_name = declare("ms_status_name", c_char_p, c_int)


def _status_table():
    # The library's own table, read until the first code it does not know,
    # so that codes added to the C library appear here without an edit.
    names = {}
    code = 0
    while True:
        name = _status_name(code).decode()
        if name == "MS_UNKNOWN":
            return names
        names[name[3:]] = code
        code += 1


#: The library's status codes: Status.OK, Status.ERR_OVERLAP, ...
Status = enum.IntEnum("Status", _status_table())
Status.__doc__ = "The status codes of libmagswim (ms_status), without the MS_ prefix."


def strerror(status):
    """The library's one-line description of a status code."""
    return _strerror(int(status)).decode()


class MagswimError(Exception):
    """A libmagswim call failed.

    Attributes: `status` (a Status, or the int for a code this package does
    not know), `message` (the library's explanation of this failure: the
    object's last error or the parameter check's text; may be empty).
    """

    def __init__(self, status, message=""):
        try:
            self.status = Status(status)
            name = "MS_" + self.status.name
        except ValueError:
            self.status = int(status)
            name = f"status {status}"
        self.message = message
        text = f"{name}: {strerror(status)}"
        if message:
            text += f": {message}"
        super().__init__(text)


def check(status, message=None):
    """Raises MagswimError unless status is MS_OK; message is a str or a
    function giving one (called only on failure)."""
    if status != 0:
        raise MagswimError(status, message() if callable(message) else (message or ""))


def check_message(fn, params):
    """The text of a `ms_*_params_check(p, msg, len)` function for params."""
    buf = ctypes.create_string_buffer(512)
    fn(ctypes.byref(params), buf, len(buf))
    return buf.value.decode(errors="replace")
