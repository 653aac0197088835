# The add-on's module state, all of it, in one place. Why there is any: evaluating a live
# object means building a skelmorph.Scene (or Mixer, or AxialBinding) from its settings,
# which costs far more than a frame change may; so each is built once and kept until what
# it was built from changes (the caches below, keyed by object name, each entry with the
# signature it was built from). And Blender calls a property's update callback on every
# assignment: while an operator fills in a new object's settings one by one, no
# re-evaluation may run on the half-filled settings (`suspended`).
import contextlib

scenes = {}  # live object name -> (signature, (skelmorph.Scene, skeleton, first, last))
mixers = {}  # blend-shapes object name -> (signature, skelmorph.Mixer)
bindings = {}  # deformed mesh object name -> (signature, binding, normal binding, loop map)
# live object name -> (its tube options, {"builder": skelmorph.TubeBuilder, "rest": its UVs at
# the first key, "rest_curve": that key's curve and frames, "rest_of": the last scene they
# were checked for}): live.tube_builder, live.rest_uvs
builders = {}
# live object name -> (live_scene's value, whether every key of it is a loop): live.skeleton_closed
closed = {}
# tube mesh name -> (topology key, what the UV map holds, its corners (mesh_data.CornerUVs),
# polygon count): what the live tube's mesh holds, so that a frame change writes only the
# positions (mesh_data.py)
written = {}

# Live keys (handlers.py): what the depsgraph handler did, counted (a test reads them):
# "updates" handler calls, "keys_read" curves read again, "refreshed" objects re-evaluated;
# live scenes (live.py) made from their text ("scenes_built") or from the cached scene with
# keys' points replaced ("scenes_edited")
counts = {"updates": 0, "keys_read": 0, "refreshed": 0, "scenes_built": 0, "scenes_edited": 0}

_suspend = [False]
_reading = [False]


def suspended():
    return _suspend[0]


@contextlib.contextmanager
def suspend():
    """No re-evaluation from property updates inside (an operator filling in settings)."""
    _suspend[0] = True
    try:
        yield
    finally:
        _suspend[0] = False


def reading():
    """True while keys are read again: reading a bevelled curve evaluates the depsgraph,
    which calls the depsgraph handler inside itself (it must do nothing then)."""
    return _reading[0]


@contextlib.contextmanager
def read_keys():
    _reading[0] = True
    try:
        yield
    finally:
        _reading[0] = False


def forget(name):
    """An object's cached values (it was removed, or its data replaced)."""
    for c in (scenes, mixers, bindings, builders):
        c.pop(name, None)


def clear():
    for c in (scenes, mixers, bindings, builders, closed, written):
        c.clear()
