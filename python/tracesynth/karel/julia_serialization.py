"""A reader for the subset of Julia's ``Serialization`` format that data files use.

Julia's standard library writes values as a stream of one-byte tags (``Serialization.jl``,
format versions up to 30). This module reads the tags that plain data needs: the header,
integers and floats, ``Bool``, ``nothing``, ``String``, ``Symbol``, ``Tuple``, ``Array``
(``Bool`` arrays run-length encoded, other bits types raw, the rest element by element),
``NamedTuple``, ``Dict``, modules, data types and back-references, and user structs and
primitive types by module path. Code (``Expr``, methods, closures), ``IdDict``, ``UnionAll``
and anonymous types are refused.

The stream names a user type but not its layout: Julia knows a struct's field count and a
primitive type's size from its definition, and so must this reader. The caller declares each
user type it expects in ``types`` (:class:`Struct` or :class:`Primitive`, keyed by module path
such as ``"HerbBenchmarks.Karel_2018.KarelState"``); a type the stream names but the caller did
not declare is an error.

Values come back as Python values: integers and floats as ``int``/``float``, ``Bool`` as
``bool``, ``nothing`` as ``None``, ``String`` as ``str``, ``Symbol`` as :class:`Symbol` (a
``str``), tuples as ``tuple``, vectors as ``list``, other arrays as :class:`Array` (the
dimensions and the values in Julia's column-major order), ``NamedTuple`` as ``dict`` (field
name to value), ``Dict`` as ``dict``, user structs as :class:`Object`, user primitive types as
:class:`Object` holding an ``int``, data types as :class:`Type`, modules as :class:`Module`.

Every fault (a truncated stream, an unknown tag, a count larger than the bytes left, a
reference to a slot not yet filled, nesting deeper than ``MAX_DEPTH``) raises ``ValueError``
naming the byte offset. Every loop is bounded by the bytes left, so no input makes the reader
hang.

>>> data = bytes.fromhex("374a4c1a040000001402e121026869")
>>> loads(data)
(2, 'hi')
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from pathlib import Path

MAX_DEPTH = 64
"""Deepest nesting of values read; deeper streams are refused rather than recursed into."""

MAX_VERSION = 30
"""The newest format version whose layout this reader follows."""


class Symbol(str):
    """A Julia ``Symbol`` (a ``str``, distinct from a Julia ``String``)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return f":{str(self)}"


@dataclass(frozen=True)
class Module:
    """A Julia module by its path, e.g. ``("HerbBenchmarks", "Karel_2018")``."""

    path: tuple[str, ...]

    def __str__(self) -> str:
        return ".".join(self.path)


@dataclass(frozen=True)
class Type:
    """A Julia data type: its name, module and parameters (types, ints, tuples of symbols)."""

    name: str
    module: Module
    params: tuple = ()

    @property
    def qualname(self) -> str:
        return f"{self.module}.{self.name}"


@dataclass
class Object:
    """An instance of a user type: its fields by name (a struct) or its integer value."""

    type: Type
    fields: dict = field(default_factory=dict)
    value: int | None = None


@dataclass
class Array:
    """A Julia array of more than one dimension: values in column-major order."""

    eltype: Type
    dims: tuple[int, ...]
    values: list

    def __getitem__(self, index: tuple[int, ...]):
        """The element at a 1-based Julia index, e.g. ``a[row, col]``."""
        flat, stride = 0, 1
        for i, n in zip(index, self.dims, strict=True):
            if not 1 <= i <= n:
                raise IndexError(f"index {index} outside {self.dims}")
            flat += (i - 1) * stride
            stride *= n
        return self.values[flat]


@dataclass(frozen=True)
class Struct:
    """A user struct type: its field names in declaration order; ``parametric`` when the type
    has type parameters (the stream then carries them); ``isbits`` when it is an immutable
    struct of plain bits (Julia then stores arrays of it inline, which this reader refuses)."""

    fields: tuple[str, ...]
    parametric: bool = False
    isbits: bool = False


@dataclass(frozen=True)
class Primitive:
    """A user primitive type (e.g. an ``@enum``): its size in bytes, read as a signed
    little-endian integer."""

    size: int


def load(path: str | Path, types: dict[str, Struct | Primitive] | None = None):
    """Reads the one value a ``Serialization.serialize(path, value)`` file holds."""
    return loads(Path(path).read_bytes(), types)


def loads(data: bytes, types: dict[str, Struct | Primitive] | None = None):
    """Reads the one value serialized in ``data`` (header included); trailing bytes are an
    error."""
    reader = _Reader(data, types or {})
    reader.header()
    value = reader.value(0)
    if reader.pos != len(data):
        raise ValueError(f"byte {reader.pos}: {len(data) - reader.pos} bytes after the value")
    return value


# Tags 1..40 stand for types, 41..59 are the format's own, 68 and up are values that a single
# byte stands for (Serialization.jl's TAGS, in order).
_TYPE_TAGS = (
    "Symbol Int8 UInt8 Int16 UInt16 Int32 UInt32 Int64 UInt64 Int128 UInt128 Float16 Float32 "
    "Float64 Char DataType Union UnionAll TypeName Tuple Array Expr LineNumberNode LabelNode "
    "GotoNode QuoteNode CodeInfo TypeVar Box MethodInstance Module Task String SimpleVector "
    "Method GlobalRef SlotNumber TypedSlot NewvarNode SSAValue"
).split()
_FORMAT_TAGS = (
    "UNDEFREF BACKREF LONGBACKREF SHORTBACKREF LONGTUPLE LONGSYMBOL LONGEXPR LONGSTRING "
    "SHORTINT64 FULL_DATATYPE WRAPPER_DATATYPE OBJECT REF_OBJECT FULL_GLOBALREF HEADER IDDICT "
    "SHARED_REF ReturnNode GotoIfNot"
).split()
TAGS = {name: i + 1 for i, name in enumerate(_TYPE_TAGS + _FORMAT_TAGS)}
"""Tag numbers by name: types by their Julia name, the format's own tags in capitals."""
VALUE_TAGS = 68
_SYMBOL_TAGS = (
    "Any Array TypeVar Box Tuple Ptr return call :: Function = == === gotoifnot A B C M N T S X "
    "Y a b c d e f g h i j k l m n o p q r s t u v w x y z add_int sub_int mul_int add_float "
    "sub_float new mul_float bitcast start done next indexed_iterate getfield meta eq_int "
    "slt_int sle_int ne_int push_loc pop_loc pop arrayset arrayref apply_type inbounds "
    "getindex setindex! Core ! + Base static_parameter convert colon #self# #temp# tuple"
).split() + [""]
_RESERVED_SLOTS = 24
_INT_LITERALS = 33

_CORE = Module(("Core",))
# Number types: name -> struct format of their bytes.
_NUMBERS = {
    "Int8": "<b",
    "UInt8": "<B",
    "Int16": "<h",
    "UInt16": "<H",
    "Int32": "<i",
    "UInt32": "<I",
    "Int64": "<q",
    "UInt64": "<Q",
    "Float16": "<e",
    "Float32": "<f",
    "Float64": "<d",
}
# Core and Base types the reader knows the layout of: whether the stream carries parameters.
_BUILTIN_PARAMETRIC = {
    "Core.Array": True,
    "Core.Tuple": True,
    "Core.NamedTuple": True,
    "Base.Dict": True,
    "Core.Bool": False,
    "Core.String": False,
    "Core.Symbol": False,
    "Core.Nothing": False,
    "Core.Any": False,
} | {f"Core.{n}": False for n in (*_NUMBERS, "Int128", "UInt128")}


def _value_tags() -> list:
    """The values tags VALUE_TAGS.. stand for, in tag order."""
    fixed = [
        (),
        Type("Bool", _CORE),
        Type("Any", _CORE),
        Type("Union{}", _CORE),
        Type("TypeofBottom", _CORE),
        Type("Type", _CORE),
        (),  # svec(): an empty SimpleVector, read as an empty tuple
        Type("Tuple", _CORE),
        False,
        True,
        None,
    ]
    symbols = [Symbol(s) for s in _SYMBOL_TAGS]
    reserved = [_RESERVED] * _RESERVED_SLOTS
    return fixed + symbols + reserved + list(range(_INT_LITERALS)) * 2


_RESERVED = object()
_VALUES = _value_tags()
assert VALUE_TAGS + len(_VALUES) == 256, "tags are one byte, 1..255"


class _Reader:
    def __init__(self, data: bytes, types: dict[str, Struct | Primitive]):
        self.data = data
        self.pos = 0
        self.types = types
        self.slots: dict[int, object] = {}
        self.counter = 0
        self.version = 0

    # -- bytes --------------------------------------------------------------------------

    def fail(self, message: str, at: int | None = None) -> ValueError:
        return ValueError(f"byte {self.pos if at is None else at}: {message}")

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > len(self.data):
            raise self.fail(f"truncated: {n} bytes needed, {len(self.data) - self.pos} left")
        chunk = self.data[self.pos : self.pos + n]
        self.pos += n
        return chunk

    def number(self, fmt: str):
        return struct.unpack(fmt, self.take(struct.calcsize(fmt)))[0]

    def count(self, fmt: str, each: int = 1) -> int:
        """A length from the stream, refused when the bytes left cannot hold that many items
        of at least ``each`` bytes: this bounds every loop by the input's size."""
        at = self.pos
        n, left = self.number(fmt), len(self.data) - self.pos
        if n < 0 or n * each > left:
            raise self.fail(f"count {n} does not fit in the {left} bytes left", at)
        return n

    def header(self) -> None:
        if self.take(1) != bytes([TAGS["HEADER"]]) or self.take(2) != b"JL":
            raise self.fail("not a Julia serialization stream (no '7JL' header)", 0)
        self.version, flags = self.take(1)[0], self.take(1)[0]
        self.take(3)
        if self.version > MAX_VERSION:
            raise self.fail(f"format version {self.version} is newer than {MAX_VERSION}", 3)
        if flags != 0x04:
            raise self.fail(f"only little-endian 64-bit streams are read (flags {flags:#x})", 4)

    # -- slots (back-references) ---------------------------------------------------------

    def reserve(self) -> int:
        self.counter += 1
        return self.counter - 1

    def backref(self, slot: int, at: int):
        if slot not in self.slots:
            raise self.fail(f"back-reference to slot {slot}, which holds nothing yet", at)
        return self.slots[slot]

    # -- values ---------------------------------------------------------------------------

    def value(self, depth: int):
        at = self.pos
        if depth > MAX_DEPTH:
            raise self.fail(f"values nested deeper than {MAX_DEPTH}")
        tag = self.take(1)[0]
        if tag == 0:
            return self.tag_value(self.take(1)[0], at)
        if tag >= VALUE_TAGS:
            return self.tag_value(tag, at)
        handler = _HANDLERS.get(tag)
        if handler is None:
            raise self.fail(f"unsupported tag {tag} ({_TAG_NAMES.get(tag, 'reserved')})", at)
        return handler(self, depth + 1, at)

    def tag_value(self, tag: int, at: int):
        """What a one-byte tag stands for: a value (>= VALUE_TAGS) or a type (1..40)."""
        if tag >= VALUE_TAGS and _VALUES[tag - VALUE_TAGS] is not _RESERVED:
            return _VALUES[tag - VALUE_TAGS]
        if 1 <= tag <= len(_TYPE_TAGS):
            return Type(_TYPE_TAGS[tag - 1], _CORE)
        raise self.fail(f"tag {tag} stands for no value", at)

    def symbol(self, n: int) -> Symbol:
        name = Symbol(self.text(n))
        if n > 7:  # Julia gives long symbols a slot as they are read
            self.slots[self.reserve()] = name
        return name

    def text(self, n: int) -> str:
        at = self.pos
        try:
            return self.take(n).decode("utf-8")
        except UnicodeDecodeError as e:
            raise self.fail(f"text is not UTF-8 ({e.reason})", at) from None

    def items(self, n: int, depth: int) -> list:
        return [self.value(depth) for _ in range(n)]

    def typed(self, depth: int, what: str) -> Type:
        at = self.pos
        t = self.value(depth)
        if not isinstance(t, Type):
            raise self.fail(f"expected the type of {what}, found {t!r}", at)
        return t

    def module(self, depth: int, at: int) -> Module:
        self.value(depth)  # the root package's UUID (an UInt128), or nothing for Core/Base
        path: list[str] = []
        while True:
            name = self.value(depth)
            if name == ():
                break
            if not isinstance(name, Symbol) or len(path) == MAX_DEPTH:
                raise self.fail(f"bad module path after {'.'.join(path) or 'its UUID'}", at)
            path.append(str(name))
        if not path:
            raise self.fail("module without a name", at)
        return Module(tuple(path))

    def datatype(self, depth: int, at: int) -> Type:
        slot = self.reserve()
        name = self.value(depth)
        module = self.value(depth)
        if not isinstance(name, Symbol) or not isinstance(module, Module):
            raise self.fail("a data type needs a name and a module", at)
        params: tuple = ()
        if self.parametric(f"{module}.{name}", at):
            params = tuple(self.items(self.count("<i"), depth))
        t = Type(str(name), module, params)
        self.slots[slot] = t
        return t

    def parametric(self, qualname: str, at: int) -> bool:
        if qualname in _BUILTIN_PARAMETRIC:
            return _BUILTIN_PARAMETRIC[qualname]
        spec = self.types.get(qualname)
        if spec is None:
            raise self.fail(f"type {qualname} is not declared (pass its layout in types)", at)
        return isinstance(spec, Struct) and spec.parametric

    def array(self, depth: int, at: int):
        slot = self.reserve()
        first = self.value(depth)
        eltype, dims = (first, self.value(depth)) if isinstance(first, Type) else (_UINT8, first)
        if isinstance(dims, int) and not isinstance(dims, bool):
            dims = (dims,)
        if not (isinstance(dims, tuple) and all(type(d) is int and d >= 0 for d in dims)):
            raise self.fail(f"bad array dimensions {dims!r}", at)
        n = 1
        for d in dims:
            n *= d
        # At least one byte per element, or per 127 of them for Bool's runs: bounds the work.
        if n > (127 if eltype == _BOOL else 1) * (len(self.data) - self.pos):
            raise self.fail(f"an array of {n} elements does not fit in the bytes left", at)
        out: list = []
        self.slots[slot] = out if len(dims) == 1 else Array(eltype, dims, out)
        out.extend(self.elements(eltype, n, depth, at))
        return self.slots[slot]

    def elements(self, eltype: Type, n: int, depth: int, at: int) -> list:
        if eltype == _BOOL:
            return self.bools(n)
        if eltype.module == _CORE and eltype.name in _NUMBERS:
            fmt = _NUMBERS[eltype.name]
            size = struct.calcsize(fmt)
            raw = self.take(n * size)
            return [struct.unpack_from(fmt, raw, i * size)[0] for i in range(n)]
        if self.isbits(eltype):
            raise self.fail(f"arrays of {eltype.qualname} are stored inline; not supported", at)
        out: list = []
        for _ in range(n):
            if self.data[self.pos : self.pos + 1] == bytes([TAGS["UNDEFREF"]]):
                self.pos += 1
                out.append(None)
            else:
                out.append(self.value(depth))
        return out

    def isbits(self, t) -> bool:
        """Whether Julia stores an array of ``t`` inline rather than element by element."""
        if not isinstance(t, Type):
            return False
        if t.module == _CORE and t.name in (*_NUMBERS, "Int128", "UInt128", "Char", "Bool"):
            return True
        if t.qualname == "Core.Tuple":
            return all(self.isbits(p) for p in t.params)
        if t.qualname == "Core.NamedTuple":
            return len(t.params) == 2 and self.isbits(t.params[1])
        spec = self.types.get(t.qualname)
        return isinstance(spec, Primitive) or (isinstance(spec, Struct) and spec.isbits)

    def bools(self, n: int) -> list[bool]:
        """Run-length encoded: each byte is the value in bit 7 and a run of 1..127."""
        out: list[bool] = []
        while len(out) < n:
            at = self.pos
            byte = self.take(1)[0]
            run = byte & 0x7F
            if run == 0 or len(out) + run > n:
                raise self.fail(f"bad Bool run {run} with {n - len(out)} values left", at)
            out.extend([bool(byte >> 7)] * run)
        return out

    def struct_value(self, depth: int, at: int, slot: int | None):
        t = self.typed(depth, "an object")
        if t.qualname == "Core.NamedTuple":
            return self.named_tuple(t, depth, at, slot)
        if t.qualname == "Base.Dict":
            return self.dict_value(depth, slot)
        spec = self.types.get(t.qualname)
        if spec is None:
            raise self.fail(f"type {t.qualname} is not declared (pass its layout in types)", at)
        obj = Object(t)
        if slot is not None:
            self.slots[slot] = obj
        if isinstance(spec, Primitive):
            obj.value = int.from_bytes(self.take(spec.size), "little", signed=True)
        else:
            obj.fields.update(zip(spec.fields, self.fields(len(spec.fields), depth), strict=True))
        return obj

    def fields(self, n: int, depth: int) -> list:
        return self.elements(Type("Any", _CORE), n, depth, self.pos)

    def named_tuple(self, t: Type, depth: int, at: int, slot: int | None) -> dict:
        names = t.params[0] if t.params else None
        if not isinstance(names, tuple) or not all(isinstance(s, Symbol) for s in names):
            raise self.fail(f"a NamedTuple type without field names: {t.params!r}", at)
        out: dict = {}
        if slot is not None:
            self.slots[slot] = out
        out.update(zip(map(str, names), self.fields(len(names), depth), strict=True))
        return out

    def dict_value(self, depth: int, slot: int | None) -> dict:
        n = self.count("<i", 2)
        out: dict = {}
        if slot is not None:
            self.slots[slot] = out
        for _ in range(n):
            at = self.pos
            key = self.value(depth)
            try:
                out[key] = self.value(depth)
            except TypeError:
                raise self.fail(f"unhashable Dict key {key!r}", at) from None
        return out


_UINT8 = Type("UInt8", _CORE)
_BOOL = Type("Bool", _CORE)


_TAG_NAMES = {n: name for name, n in TAGS.items()}


def _number(fmt: str):
    return lambda r, depth, at: r.number(fmt)


def _ref_object(r: _Reader, depth: int, at: int):
    return r.struct_value(depth, at, r.reserve())


def _shared_ref(r: _Reader, depth: int, at: int):
    slot = r.reserve()
    r.slots[slot] = r.value(depth)
    return r.slots[slot]


def _handlers() -> dict:
    """What follows each tag the reader supports: a function of the reader, the nesting depth
    and the tag's offset."""
    numbers = {TAGS[name]: _number(fmt) for name, fmt in _NUMBERS.items()}
    return numbers | {
        TAGS["Int128"]: lambda r, depth, at: int.from_bytes(r.take(16), "little", signed=True),
        TAGS["UInt128"]: lambda r, depth, at: int.from_bytes(r.take(16), "little"),
        TAGS["SHORTINT64"]: _number("<i"),
        TAGS["Symbol"]: lambda r, depth, at: r.symbol(r.count("<B")),
        TAGS["LONGSYMBOL"]: lambda r, depth, at: r.symbol(r.count("<i")),
        TAGS["String"]: lambda r, depth, at: r.text(r.count("<B")),
        TAGS["LONGSTRING"]: lambda r, depth, at: r.text(r.count("<q")),
        TAGS["Tuple"]: lambda r, depth, at: tuple(r.items(r.count("<B"), depth)),
        TAGS["LONGTUPLE"]: lambda r, depth, at: tuple(r.items(r.count("<i"), depth)),
        TAGS["SHORTBACKREF"]: lambda r, depth, at: r.backref(r.number("<H"), at),
        TAGS["BACKREF"]: lambda r, depth, at: r.backref(r.number("<i"), at),
        TAGS["LONGBACKREF"]: lambda r, depth, at: r.backref(r.number("<q"), at),
        TAGS["Module"]: lambda r, depth, at: r.module(depth, at),
        TAGS["DataType"]: lambda r, depth, at: r.datatype(depth, at),
        TAGS["Array"]: lambda r, depth, at: r.array(depth, at),
        TAGS["OBJECT"]: lambda r, depth, at: r.struct_value(depth, at, None),
        TAGS["REF_OBJECT"]: _ref_object,
        TAGS["SHARED_REF"]: _shared_ref,
    }


_HANDLERS = _handlers()
