"""The type stubs (skelmorph/__init__.pyi) against the module as it runs: every function's and
method's parameter names, order, kinds (keyword-only or not) and defaults, so that the stubs
cannot drift from the bindings (python/src/bind_*.cpp, where the defaults and docstrings live)
or from the pure-Python layer (skelmorph/__init__.py, read with inspect.signature).

pybind11 writes a function's signature as the first line of its __doc__ ("tube(curve: handle,
..., sides: int = 16, ...) -> Mesh"); a replaced __init__ (binding.h's refuseSecondInit) keeps
the constructor's line in its docstring."""

import ast
import inspect
import pathlib

import pytest

import skelmorph
from skelmorph import _skelmorph

STUBS = pathlib.Path(skelmorph.__file__).with_name("__init__.pyi")
ANY = object()  # a stub default written `...`: any default
NONE = object()  # no default
# Stub classes that are no runtime class: scene_files returns a types.SimpleNamespace.
NOT_CLASSES = {"SceneFiles"}


def _split_top(text):
    """`text` cut at its commas outside brackets and quotes."""
    parts, depth, quote, start = [], 0, None, 0
    for i, c in enumerate(text):
        if quote:
            quote = None if c == quote and text[i - 1] != "\\" else quote
        elif c in "'\"":
            quote = c
        elif c in "([{<":
            depth += 1
        elif c in ")]}>":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def _literal(text):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text  # a repr that is no literal: compared as text


def _doc_params(doc, name):
    """(name, keyword_only, default) of the signature line `name(...)` in a pybind11 __doc__."""
    line = next((ln for ln in (doc or "").splitlines() if ln.startswith(name + "(")), None)
    assert line is not None, f"{name}: no signature line in its __doc__: {doc!r}"
    body, depth = line[len(name) + 1:], 1
    for end, c in enumerate(body):
        depth += (c in "([") - (c in ")]")
        if depth == 0:
            break
    params, kw_only = [], False
    for p in _split_top(body[:end]):
        if p == "*":
            kw_only = True
            continue
        if p.startswith("*"):
            params.append((p.split(":")[0], True, NONE))
            continue
        pname, _, rest = p.partition(":")
        default = _literal(rest.split(" = ", 1)[1]) if " = " in rest else NONE
        params.append((pname.strip(), kw_only, default))
    return params


def _runtime_params(obj, name):
    if inspect.isfunction(obj):  # the pure-Python layer
        out = []
        for p in inspect.signature(obj).parameters.values():
            star = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
            out.append((star + p.name, p.kind in (p.KEYWORD_ONLY, p.VAR_POSITIONAL, p.VAR_KEYWORD),
                        NONE if p.default is p.empty else p.default))
        return out
    return _doc_params(obj.__doc__, name)


def _stub_params(fn):
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [NONE] * (len(positional) - len(a.defaults)) + list(a.defaults)
    out = [(p.arg, False, d) for p, d in zip(positional, defaults)]
    if a.vararg:
        out.append(("*" + a.vararg.arg, True, NONE))
    out += [(p.arg, True, NONE if d is None else d) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        out.append(("**" + a.kwarg.arg, True, NONE))

    def value(d):
        if d is NONE:
            return NONE
        if isinstance(d, ast.Constant) and d.value is Ellipsis:
            return ANY
        return _literal(ast.unparse(d))
    return [(n, k, value(d)) for n, k, d in out]


def _decorated(fn, name):
    return any(isinstance(d, ast.Name) and d.id == name for d in fn.decorator_list)


def stub_entries(text):
    """{qualified name: (FunctionDef, is a method)} and {class: [its attributes]} of the stubs."""
    functions, classes = {}, {}
    for node in ast.parse(text).body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = (node, False)
        elif isinstance(node, ast.ClassDef):
            attrs = classes.setdefault(node.name, [])
            for item in node.body:
                if isinstance(item, ast.AnnAssign):
                    attrs.append(item.target.id)
                elif isinstance(item, ast.FunctionDef):
                    attrs.append(item.name)
                    if not _decorated(item, "property"):
                        functions[node.name + "." + item.name] = (
                            item, not _decorated(item, "staticmethod"))
    return functions, classes


def mismatches(text):
    """Every difference between the stubs `text` and the running module, one line each."""
    functions, classes = stub_entries(text)
    out = []
    for qual, (fn, is_method) in sorted(functions.items()):
        if qual.split(".")[0] in NOT_CLASSES:
            continue
        obj = skelmorph
        for part in qual.split("."):
            obj = getattr(obj, part, None)
        if obj is None:
            out.append(f"{qual}: in the stubs, not in the module")
            continue
        want = _stub_params(fn)
        have = _runtime_params(obj, qual.split(".")[-1])
        if is_method:  # self: typed by pybind11, bare in the stubs
            want, have = want[1:], have[1:]
        names = lambda ps: [p[0] for p in ps]  # noqa: E731
        if names(want) != names(have):
            out.append(f"{qual}: parameters {names(want)} in the stubs, {names(have)} at run time")
            continue
        for (n, kw, d), (_, rkw, rd) in zip(want, have):
            if kw != rkw:
                out.append(f"{qual}({n}): keyword-only {kw} in the stubs, {rkw} at run time")
            if d is ANY and rd is not NONE:
                continue
            if d is not rd and (d is NONE or rd is NONE or type(d) is not type(rd) or d != rd):
                show = lambda v: "no default" if v is NONE else repr(v)  # noqa: E731
                out.append(f"{qual}({n}): default {show(d)} in the stubs, {show(rd)} at run time")
    # The other way: what the module offers is in the stubs.
    for name in sorted(set(skelmorph.__all__) | {n for n in dir(_skelmorph) if n[0] != "_"}):
        if name not in functions and name not in classes:
            out.append(f"{name}: in the module, not in the stubs")
    for cls, attrs in sorted(classes.items()):
        runtime = getattr(skelmorph, cls, None)
        if cls in NOT_CLASSES or runtime is None:
            continue
        for a in attrs:
            if not hasattr(runtime, a):
                out.append(f"{cls}.{a}: in the stubs, not in the module")
        for a in sorted(vars(runtime)):
            if a[0] != "_" and a not in attrs:
                out.append(f"{cls}.{a}: in the module, not in the stubs")
    return out


def test_every_stub_signature_is_the_modules():
    assert mismatches(STUBS.read_text()) == []


def test_the_python_layer_takes_the_bindings_defaults():
    # blend and blend_weighted spell the options again (inspect.signature shows them): the same
    # names and defaults as the classes they make
    def options(obj, name, drop):
        return [p for p in _runtime_params(obj, name) if p[0] not in drop]
    assert options(skelmorph.blend, "blend", {"key0", "key1", "t", "return_frames"}) == options(
        skelmorph.Blender.__init__, "__init__", {"self", "key0", "key1"})
    assert options(skelmorph.blend_weighted, "blend_weighted", {"keys", "weights"}) == options(
        skelmorph.Mixer.__init__, "__init__", {"self", "keys"}) + options(
        skelmorph.Mixer.evaluate, "evaluate", {"self", "weights"})[::-1]


def test_every_function_and_method_is_compared():
    functions, _ = stub_entries(STUBS.read_text())
    for qual in ["blend", "blend_weighted", "tube", "convolve", "Blender.__init__",
                 "Blender.evaluate", "Mixer.__init__", "Mixer.evaluate", "Scene.run",
                 "Scene.from_toml", "AxialBinding.__init__", "AxialBinding.deform", "frame_path"]:
        assert qual in functions, qual


@pytest.mark.parametrize("old,new,says", [
    ("cap_rings: int = 8", "cap_rings: int = 9", "tube(cap_rings): default 9 in the stubs, 8"),
    ('interp: str = "linear",\n                   return_frames',
     'interp: str = "smooth",\n                   return_frames', "blend_weighted(interp)"),
    ("lambda_: float = 1.2", "lambda_: float = 1.25", "convolve(lambda_)"),
    ('roll: str = "frenet", twist_mode: str = "separate",\n                 samples: Optional[int] '
     '= None, closed', 'roll: str = "minimal", twist_mode: str = "separate",\n                 '
     'samples: Optional[int] = None, closed', "Blender.__init__(roll)"),
    ("skip_existing: bool = False", "skip_existing: bool = True", "Scene.run(skip_existing)"),
    ("def frame_path(folder: str, name: str", "def frame_path(folder: str, stem: str",
     "frame_path: parameters"),
    ("    def contacts(self) -> List[str]: ...\n", "", "Scene.contacts: in the module"),
    ("def blend(key0: ArrayLike, key1: ArrayLike, t: Times, *,",
     "def blend(key0: ArrayLike, key1: ArrayLike, t: Times,", "blend(method): keyword-only"),
])
def test_a_drifted_stub_is_found(old, new, says):
    # the comparison has teeth: one default, name or method changed in the stubs is reported
    text = STUBS.read_text()
    assert old in text
    found = mismatches(text.replace(old, new, 1))
    assert any(says in line for line in found), found
