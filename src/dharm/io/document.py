"""Reading a YAML or JSON document from disk with errors that name the file and line."""

from __future__ import annotations

import json
import re
from pathlib import Path


def unique_key_loader():
    """Return a safe YAML loader that refuses a mapping with the same key twice."""
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        def construct_mapping(self, node, deep=False):
            # A merge key (``<<: *defaults``) brings in an anchored mapping's keys, which
            # the mapping's own keys override (YAML's rule): only those written in this
            # mapping must be distinct. SafeLoader merges them below, the expanded size
            # bounded beforehand by `_check_size` as for any alias.
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == _MERGE:
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    duplicate = key in seen
                except TypeError:  # an unhashable key: the normal constructor explains it
                    break
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"the key {key!r} appears twice", key_node.start_mark
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):
            _check_number(node, _STRICT_INT)
            return super().construct_yaml_int(node)

        def construct_yaml_float(self, node):
            _check_number(node, _STRICT_FLOAT, _SPECIAL_FLOAT, _STRICT_INT)
            return super().construct_yaml_float(node)

    # Numbers as JSON writes them, nothing else: YAML 1.1 also reads 1_0 as 10, 010 as
    # 8, 0x1f, 0b11 and 1:30 (90) as integers and 1_0.5 as a float, silent surprises in
    # a robot file; those stay text, which the field reader refuses by name. YAML 1.1
    # reads 1e-3 (no dot) as text; engineers write it as a number.
    number_tags = (_INT, _FLOAT)
    UniqueKeyLoader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in pairs if tag not in number_tags]
        for first, pairs in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    UniqueKeyLoader.add_implicit_resolver(_INT, _STRICT_INT, list("-+0123456789"))
    UniqueKeyLoader.add_implicit_resolver(_FLOAT, _STRICT_FLOAT, list("-+0123456789."))
    UniqueKeyLoader.add_implicit_resolver(_FLOAT, _SPECIAL_FLOAT, list("-+."))
    UniqueKeyLoader.add_constructor(_INT, UniqueKeyLoader.construct_yaml_int)
    UniqueKeyLoader.add_constructor(_FLOAT, UniqueKeyLoader.construct_yaml_float)
    return UniqueKeyLoader


_INT, _FLOAT = "tag:yaml.org,2002:int", "tag:yaml.org,2002:float"
_MERGE = "tag:yaml.org,2002:merge"
_STRICT_INT = re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$")
_STRICT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+(?=[eE]))(?:[eE][-+]?[0-9]+)?$")
_SPECIAL_FLOAT = re.compile(r"^(?:[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")


#: Largest robot or task file read [bytes]: real ones hold a few kilobytes, and PyYAML
#: reads about 2 MB a second.
MAX_BYTES = 1 << 20
#: Deepest nesting of lists and mappings (a task file needs 5).
MAX_DEPTH = 32
#: Most values a document may hold, as written and with YAML aliases expanded: PyYAML
#: builds about 30,000 a second, a robot or task file holds a few hundred.
MAX_VALUES = 20_000
#: Most digits of an integer (Python's own bound on converting text to int).
MAX_DIGITS = 4300
_PLAIN = (dict, list, str, int, float, bool, type(None))


class _Refused(Exception):
    """A document that is syntactically fine but beyond what dharm reads."""


def read_document(path, error):
    """Return the parsed content of a .json file or a YAML file at `path`.

    `error` is the DharmError subclass to raise; its message names the file and, for a
    syntax error, the line. The document is bounded before it is built: at most
    MAX_BYTES, MAX_DEPTH levels of nesting, MAX_VALUES values as written and with YAML
    aliases expanded (an alias bomb fails in milliseconds), plain values only
    (mappings, lists, text, numbers, booleans, null: no ``!!set``, dates or binary), no
    key twice, and numbers of at most MAX_DIGITS digits.
    """
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_BYTES:
            raise error(
                f"{p}: the file has {size:,} bytes; a robot or task file has at most {MAX_BYTES:,}"
            )
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{p}: cannot read the file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise error(f"{p}: not UTF-8 text (byte {exc.start}); expected YAML or JSON") from None
    try:
        data = _json(text) if p.suffix.lower() == ".json" else _yaml(text)
        _check_plain(data)
    except _Refused as exc:
        raise error(f"{p}: {exc}") from None
    except RecursionError:
        raise error(f"{p}: {_too_deep('document')}") from None
    return data


def _too_deep(where: str) -> str:
    return f"{where}: nested more than {MAX_DEPTH} levels deep; expected at most {MAX_DEPTH}"


def _check_number(node, *forms) -> None:
    # An explicit tag (!!int 0x10, !!float 1_0) reaches YAML 1.1's readers, which take
    # forms JSON does not write; those are refused here as the implicit ones are.
    where = f"line {node.start_mark.line + 1}"
    if not any(form.match(node.value) for form in forms):
        raise _Refused(f"{where}: expected a number as JSON writes it, got {node.value[:40]!r}")
    _check_digits(node.value, where)


def _check_digits(digits: str, where: str) -> None:
    # Python refuses longer integers itself, with advice (sys.set_int_max_str_digits)
    # meant for programmers, not for the author of a robot file.
    count = len(digits.lstrip("+-").replace("_", ""))
    if count > MAX_DIGITS:
        raise _Refused(
            f"{where}: a number of {count:,} digits; expected a number of at most "
            f"{MAX_DIGITS:,} digits"
        )


def _json(text: str):
    def pairs(items):
        seen = set()
        for key, _ in items:
            if key in seen:
                raise _Refused(f"the key {key!r} appears twice in one mapping")
            seen.add(key)
        return dict(items)

    def parse_int(digits: str) -> int:
        if len(digits) > MAX_DIGITS:  # the line is looked up only for the message
            _check_digits(digits, f"line {text.count(chr(10), 0, text.find(digits)) + 1}")
        return int(digits)

    try:
        return json.loads(text, object_pairs_hook=pairs, parse_int=parse_int)
    except RecursionError:  # json's C scanner refuses deep nesting quickly; name the line
        raise _Refused(_too_deep(f"line {_flow_depth(text)[1]}")) from None
    except json.JSONDecodeError as exc:
        raise _Refused(f"line {exc.lineno}: not valid JSON ({exc.msg})") from None
    except ValueError as exc:  # a value Python itself refuses to build
        raise _Refused(f"not a number dharm reads ({_cut(exc)})") from None


def _flow_depth(text: str) -> tuple[int, int]:
    """Return the deepest nesting of [ and { in `text` (outside quotes and comments) and its line."""
    # PyYAML's parser slows down quadratically with flow depth (50,000 brackets: 2 s);
    # this scan is linear and lets a hostile file fail before parsing.
    if text.count("[") + text.count("{") <= MAX_DEPTH:  # cannot nest deeper: no scan
        return 0, 0
    depth = deepest = 0
    quote = None
    number = 0
    for number, line in enumerate(text.splitlines(), 1):  # noqa: B007  (the line is returned)
        for i, ch in enumerate(line):
            if quote:
                if ch == quote:
                    quote = None
            elif ch in "\"'":
                quote = ch
            elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
                break
            elif ch in "[{":
                depth += 1
                deepest = max(deepest, depth)
            elif ch in "]}":
                depth = max(depth - 1, 0)
        if deepest > MAX_DEPTH:
            break
    return deepest, number


def _yaml(text: str):
    import yaml

    deepest, line = _flow_depth(text)
    if deepest > MAX_DEPTH:
        raise _Refused(_too_deep(f"line {line}"))
    _count_nodes(text)
    loader = unique_key_loader()(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_size(node)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else "document"
        raise _Refused(f"{line}: not valid YAML ({_cut(getattr(exc, 'problem', exc))})") from None
    except ValueError as exc:  # a value Python itself refuses to build
        raise _Refused(f"not a value dharm reads ({_cut(exc)})") from None
    finally:
        loader.dispose()


def _count_nodes(text: str) -> None:
    # Before PyYAML builds anything: a 4 MB list of numbers would take minutes to build.
    # libyaml's event stream counts a million values a second; without it, PyYAML's own.
    import yaml

    count = 0
    kinds = (yaml.ScalarEvent, yaml.AliasEvent, yaml.CollectionStartEvent)
    try:
        for event in yaml.parse(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
            count += isinstance(event, kinds)
            if count > MAX_VALUES:
                raise _Refused(
                    f"line {event.start_mark.line + 1}: more than {MAX_VALUES:,} values; "
                    f"expected at most {MAX_VALUES:,} (a robot or task file holds a few hundred)"
                )
    except yaml.YAMLError:
        return  # the parse that follows names the problem and its line


def _check_size(root) -> None:
    # Count values with aliases expanded, without expanding them: an alias is a shared
    # node, so each node's expanded size is computed once.
    import yaml

    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if key in size and not done:
            continue
        if isinstance(node, yaml.ScalarNode):
            size[key], depth[key] = 1, 0
            continue
        children = (
            [c for pair in node.value for c in pair]
            if isinstance(node, yaml.MappingNode)
            else list(node.value)
        )
        if not done:
            if len(stack) > 4 * MAX_VALUES:
                raise _Refused(f"more than {MAX_VALUES:,} values")
            size[key] = -1  # in progress: a node that contains itself is a cycle
            stack.append((node, True))
            for c in children:
                if size.get(id(c)) == -1:
                    raise _Refused("a YAML alias refers to a mapping or list that contains it")
                stack.append((c, False))
            continue
        size[key] = 1 + sum(size[id(c)] for c in children)
        depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
        where = f"line {node.start_mark.line + 1}"
        if size[key] > MAX_VALUES:
            raise _Refused(
                f"{where}: YAML anchors and aliases expand to more than {MAX_VALUES:,} values; "
                f"expected at most {MAX_VALUES:,} (a robot or task file needs a few hundred)"
            )
        if depth[key] > MAX_DEPTH:
            raise _Refused(_too_deep(where))


def _check_plain(data) -> None:
    # Values a robot or task file can hold; YAML tags such as !!set, !!binary or a date
    # construct other types that no field expects.
    stack = [(data, "document", 0)]
    count = 1
    while stack:
        value, where, level = stack.pop()
        if isinstance(value, (dict, list)):
            count += len(value)  # counted before walking: JSON's are built fast, not walked
            if count > MAX_VALUES:
                raise _Refused(
                    f"{where}: more than {MAX_VALUES:,} values; expected at most "
                    f"{MAX_VALUES:,} (a robot or task file holds a few hundred)"
                )
        if level > MAX_DEPTH:
            raise _Refused(_too_deep(re.split(r"[.\[]", where)[0]))
        if not isinstance(value, _PLAIN):
            raise _Refused(
                f"{where}: a {type(value).__name__} (a YAML tag such as !!set, !!binary or a "
                "date) is not a value dharm reads; expected a mapping, list, text, number, "
                "true/false or null"
            )
        if isinstance(value, dict):
            for k, v in value.items():
                if not isinstance(k, (str, int, float, bool, type(None))):
                    raise _Refused(
                        f"{where}: a mapping key must be plain text, got a {type(k).__name__}"
                    )
                stack.append((v, f"{k}" if where == "document" else f"{where}.{k}", level + 1))
        elif isinstance(value, list):
            stack.extend((v, f"{where}[{i}]", level + 1) for i, v in enumerate(value))


def _cut(text, limit: int = 160) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 1] + "…"
