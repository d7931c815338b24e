"""glTF 2.0 / GLB, read by pixelview itself (not through ``trimesh.exchange.gltf``: trimesh
ignores sparse accessors, returns zeros for Draco meshes, drops ``TRIANGLE_FAN`` and
``TEXCOORD_1``, quantises ``COLOR_0`` and ``baseColorFactor`` to 8 bits, ignores
``KHR_texture_transform``, fails with raw ``IndexError``/``AssertionError`` on broken files and
reads any URI its resolver allows). Every field of the (untrusted) JSON is type- and
range-checked before use, and every referenced file goes through
:class:`~pixelview.scene.readers.resolve.SafeResolver` (model folder only, no network).

Modules, in reading order (each imports only those above it):

- :mod:`.document`: container (GLB chunks or JSON), version and required extensions, buffers,
  checked JSON access (``Doc``, ``Bad``);
- :mod:`.accessors`: strided / normalised / sparse accessors, Draco;
- :mod:`.materials`: materials, textures, images;
- :mod:`.nodes`: the node hierarchy of the default scene;
- :mod:`.skins`: skins and joint influences;
- :mod:`.meshes`: primitives -> draw items, morph targets;
- :mod:`.animations`: animation channels;
- :mod:`.build`: the scene, returned as a :class:`~pixelview.scene.model.ReadResult`.

Fatal problems (container, JSON, version, a required extension we lack, a missing or refused
buffer) raise ``LoadError``; a broken primitive, node, skin, channel or texture is skipped or
repaired with a warning.
"""

from __future__ import annotations

from ...model import ReadResult
from ...objects import gltf_settings
from .build import build_scene
from .document import Doc, load_buffers, parse_container


def read_gltf(ctx, data: bytes) -> ReadResult:
    """The scene of a glTF/GLB file's bytes."""
    tree, bin_chunk = parse_container(ctx, data)
    doc = Doc(ctx, tree, bin_chunk)
    load_buffers(doc)
    result = build_scene(doc)
    gltf_settings(tree, result.items, ctx.warn, ctx.path.parent)      # extras.pixelview, docs/objects.md
    return result
