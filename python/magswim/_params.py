"""Parameter structures: ctypes mirrors of the C structs, filled with the
library's defaults on construction."""

import ctypes
import enum

from .errors import check, check_message


def enum_value(kind, value, name):
    """An IntEnum member from a member, its int value or its name in any case."""
    if isinstance(value, str):
        try:
            return kind[value.upper()]
        except KeyError:
            choices = ", ".join(m.name.lower() for m in kind)
            raise ValueError(f"{name}: {value!r} is not one of {choices}") from None
    try:
        return kind(value)
    except ValueError:
        raise ValueError(f"{name}: {value!r} is not a {kind.__name__}") from None


class Params(ctypes.Structure):
    """Base of the parameter structures.

    `P(**changes)` is the library's defaults (`ms_*_params_default`) with the
    named fields changed; unknown names raise AttributeError. Enum fields take
    a member, its value or its name (`level="torques"`); array fields any
    sequence. `check()` returns the library's explanation of what is wrong
    ("" when valid) and `validate()` raises MagswimError with it.
    """

    _default = None  # the C function that fills the defaults
    _check = None    # the C function that checks, or None
    _enums = {}      # field name -> IntEnum
    _hidden = ()     # fields the package manages itself

    def __init__(self, **changes):
        super().__init__()
        check(type(self)._default(ctypes.byref(self)))
        self.update(**changes)

    def update(self, **changes):
        """Changes the named fields; returns self."""
        for k, v in changes.items():
            setattr(self, k, v)
        return self

    @classmethod
    def names(cls):
        """The user-settable field names, in C order."""
        return [f[0] for f in cls._fields_ if f[0] not in cls._hidden]

    def __setattr__(self, name, value):
        if name not in self.names():
            raise AttributeError(f"{type(self).__name__} has no parameter {name!r} "
                                 f"(parameters: {', '.join(self.names())})")
        if name in self._enums:
            value = enum_value(self._enums[name], value, name)
        else:
            ftype = dict(self._fields_)[name]
            if issubclass(ftype, ctypes.Array):
                value = ftype(*value)
        super().__setattr__(name, value)

    def _set_hidden(self, name, value):
        super().__setattr__(name, value)

    def get(self, name):
        """A field as a Python value: enums as members, arrays as tuples."""
        v = getattr(self, name)
        if name in self._enums:
            return self._enums[name](v)
        if isinstance(v, ctypes.Array):
            return tuple(v)
        return v

    def as_dict(self):
        """The fields as a dict of Python values."""
        return {n: self.get(n) for n in self.names()}

    def copy(self):
        """An independent copy."""
        c = type(self).__new__(type(self))
        ctypes.Structure.__init__(c)
        ctypes.memmove(ctypes.byref(c), ctypes.byref(self), ctypes.sizeof(self))
        return c

    def check(self):
        """The library's one-line explanation of what is wrong ("" when valid)."""
        return check_message(type(self)._check, self)

    def validate(self):
        """Raises MagswimError (with the check's message) unless valid; returns self."""
        check(type(self)._check(ctypes.byref(self), None, 0), self.check)
        return self

    def __eq__(self, other):
        return type(self) is type(other) and self.as_dict() == other.as_dict()

    def __repr__(self):
        fields = ", ".join(
            f"{k}={v.name.lower() if isinstance(v, enum.Enum) else v!r}"
            for k, v in self.as_dict().items())
        return f"{type(self).__name__}({fields})"
