# SPDX-License-Identifier: MIT
"""Materials: Illum's per-material values, and their defaults derived from
what the artist already set in Blender.

The mapping from a Principled BSDF (the node linked to the active Material
Output's Surface) or, without nodes, from the material's viewport settings:

  kd       = base colour * (1 - metallic) * (1 - transmission): Principled's
             diffuse lobe is what neither the metal nor the glass takes, so
             kd + reflect + transmit never exceeds 1
  ks       = mix(specular, base colour, metallic) * (1 - roughness)
             (specular is Principled's "Specular", 0.5 by default)
  n        = 2 / r^4 - 2 with r = roughness, clamped to [1, 1000]: the usual
             correspondence of a Phong exponent with a Beckmann roughness
             alpha = r^2 (n = 2/alpha^2 - 2); roughness 0.5 gives n = 30
  ka       = kd (not separate)
  emission = emission colour * emission strength
  reflect  = metallic * (1 - roughness), in the colour reflect_color =
             base colour (a metal reflects its own colour; white when not
             metallic): rho_rg = reflect * reflect_color per channel
  transmit = transmission * (1 - metallic) (the dielectric's share)
  ior      = IOR (at least 1)
  tint     = base colour when transmission > 0, else white
  fresnel  = transmit > 0: glass reflects F transmit (more at grazing
             angles, everything past the critical angle) and transmits
             (1 - F) transmit

Every colour is clamped to the format's [0,1] (emission to >= 0). Once the
values are derived they are stored on the material (material.illum) and are
the artist's to change; "Set from Blender Material" derives them again.

Image textures (issue 14): an Image Texture node linked into the Principled
BSDF's Base Color (directly, or through a UV Map node and/or a Mapping node,
whose map becomes the texture's uv_transform) becomes the material's
kd_texture, with the colour's numbers then white (kd = (1 - metallic)(1 - transmission), tint and reflect colour
white: the image is the colour), its colour space "srgb" unless the image is
Non-Color/Raw/Linear data, its extension Repeat/Extend/Mirror as the wrap.
Likewise an image into Specular (Specular IOR Level) becomes the
ks_texture, with ks = (1 - roughness) in white (the image is the Specular
value; only for metallic 0, where ks is specular * (1 - roughness)), and an
image into Emission (Emission Color) the emission_texture, with emission =
the strength in white. Roughness is not followed: the shininess
2/r^4 - 2 is no multiple of an image, which is what an n_texture is.
Every export follows the node tree again (the texture is not a stored
value). An image file on disk is referenced where it is; a packed or
generated image (or one with unsaved edits) is written out as a PNG into
the image folder: beside the scene file when one is saved, else a temporary
folder. Node set-ups it cannot follow (a texture into another input, a
node between the image and the BSDF, a Mapping node driven by other nodes or
of type Normal, a UV map other than the mesh's active render map, box/sphere projection) are named
in a warning with the material, and the socket's own value is used.
"""
import contextlib
import os
import struct
import tempfile
import zlib

from .. import capi

FIELDS = ("kd", "ks", "n", "use_ka", "ka", "emission", "reflect", "reflect_color", "transmit", "ior", "tint",
          "fresnel")


def _clamp01(x):
    return min(max(float(x), 0.0), 1.0)


def _rgb01(c):
    return tuple(_clamp01(v) for v in c[:3])


def _input(node, *names, default=None):
    for name in names:
        sock = node.inputs.get(name)
        if sock is not None and hasattr(sock, "default_value"):
            return sock.default_value
    return default


def _surface_node(material):
    tree = material.node_tree if material.use_nodes else None
    if tree is None:
        return None
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"]
    active = [n for n in outputs if n.is_active_output] or outputs
    for out in active:
        surf = out.inputs.get("Surface")
        if surf is not None and surf.is_linked:
            return surf.links[0].from_node
    return None


def derive_from_blender(material):
    """The Illum values a Blender material implies (the mapping above), as a dict."""
    base, metallic, specular, roughness = (0.8, 0.8, 0.8), 0.0, 0.5, 0.5
    emission, transmission, ior = (0.0, 0.0, 0.0), 0.0, 1.45
    node = _surface_node(material) if material is not None else None
    if node is not None and node.type == "BSDF_PRINCIPLED":
        base = tuple(_input(node, "Base Color", default=(0.8, 0.8, 0.8, 1.0))[:3])
        metallic = float(_input(node, "Metallic", default=0.0))
        specular = float(_input(node, "Specular", "Specular IOR Level", default=0.5))
        roughness = float(_input(node, "Roughness", default=0.5))
        strength = float(_input(node, "Emission Strength", default=1.0))
        ecol = _input(node, "Emission", "Emission Color", default=(0.0, 0.0, 0.0, 1.0))
        emission = tuple(float(v) * strength for v in ecol[:3])
        transmission = float(_input(node, "Transmission", "Transmission Weight", default=0.0))
        ior = float(_input(node, "IOR", default=1.45))
    elif node is not None and node.type in {"BSDF_DIFFUSE", "EMISSION"}:
        col = tuple(_input(node, "Color", default=(0.8, 0.8, 0.8, 1.0))[:3])
        if node.type == "EMISSION":
            strength = float(_input(node, "Strength", default=1.0))
            base, emission = (0.0, 0.0, 0.0), tuple(v * strength for v in col)
        else:
            base, specular = col, 0.0
    elif material is not None:
        base = tuple(material.diffuse_color[:3])
        metallic = float(material.metallic)
        specular = float(material.specular_intensity)
        roughness = float(material.roughness)
    metallic, specular, roughness, transmission = (
        _clamp01(metallic), _clamp01(specular), _clamp01(roughness), _clamp01(transmission))
    base = _rgb01(base)
    transmit = transmission * (1.0 - metallic)
    kd = tuple(c * (1.0 - metallic) * (1.0 - transmission) for c in base)
    ks = tuple((specular * (1.0 - metallic) + c * metallic) * (1.0 - roughness) for c in base)
    r4 = roughness ** 4
    n = 1000.0 if r4 <= 2.0 / 1002.0 else min(max(2.0 / r4 - 2.0, 1.0), 1000.0)
    return {
        "kd": kd,
        "ks": _rgb01(ks),
        "n": n,
        "use_ka": False,
        "ka": kd,
        "emission": tuple(max(float(v), 0.0) for v in emission),
        "reflect": metallic * (1.0 - roughness),
        "reflect_color": base if metallic > 0.0 else (1.0, 1.0, 1.0),
        "transmit": transmit,
        "ior": max(ior, 1.0),
        "tint": base if transmission > 0.0 else (1.0, 1.0, 1.0),
        "fresnel": transmit > 0.0,
    }


def initialize_from_blender(material, keep=()):
    """Stores the derived values on material.illum (but the fields in `keep`)."""
    values = derive_from_blender(material)
    props = material.illum
    for field in FIELDS:
        if field not in keep:
            setattr(props, field, values[field])
    props.initialized = True


def material_values(material):
    """The values to render a material with: its stored Illum values, or the
    derived ones while it was never initialized. `material` may be None (an
    empty slot): then the format's defaults with Blender's grey."""
    if material is None:
        return derive_from_blender(None)
    props = material.illum
    if not props.initialized:
        return derive_from_blender(material)
    return {f: getattr(props, f) for f in FIELDS}


DEFAULT_NAME = "Illum Default"


def material_desc(name, values):
    """An IllumMaterialDesc with the library's defaults and these values."""
    d = capi.material_desc()
    d.name = name.encode("utf-8")
    d.kd[:] = tuple(values["kd"])
    d.ks[:] = tuple(values["ks"])
    d.n = values["n"]
    d.has_ka = 1 if values["use_ka"] else 0
    d.ka[:] = tuple(values["ka"])
    d.emission[:] = tuple(values["emission"])
    d.reflect = values["reflect"]
    rho = tuple(values["reflect"] * c for c in values.get("reflect_color", (1.0, 1.0, 1.0)))
    if hasattr(d, "has_reflect_color") and len(set(rho)) > 1:
        d.has_reflect_color = 1
        d.reflect_color[:] = rho
    d.transmit = values["transmit"]
    d.ior = values["ior"]
    d.tint[:] = tuple(values["tint"])
    d.fresnel = 1 if values["fresnel"] else 0
    return d


# Where packed and generated images are written: set by image_folder().
_image_folder = None
_temporary_folder = None


@contextlib.contextmanager
def image_folder(path):
    """Packed and generated images go into `path` (the scene file's folder)
    while the block runs; elsewhere into one temporary folder per session."""
    global _image_folder
    previous, _image_folder = _image_folder, path
    try:
        yield
    finally:
        _image_folder = previous


def _output_folder():
    global _temporary_folder
    if _image_folder is not None:
        return _image_folder
    if _temporary_folder is None:
        _temporary_folder = tempfile.mkdtemp(prefix="illum-images-")
    return _temporary_folder


_RAW_SPACES = {"Non-Color", "Raw", "Linear", "Linear Rec.709", "Linear CIE-XYZ E", "XYZ", "Utility - Raw"}
_WRAPS = {"REPEAT": capi.WRAP_REPEAT, "EXTEND": capi.WRAP_CLAMP, "MIRROR": capi.WRAP_MIRROR}


def _safe_name(name):
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in name) or "image"


def image_file(image):
    """(file, linear): a file holding the image's pixels (its own file when
    it is on disk unchanged, its packed bytes, else a PNG of its pixels
    written into the image folder: generated, or edited and not saved) and
    whether that file holds linear values (a PNG written from a float
    buffer, which Blender keeps linear). (None, False) when Blender has no
    pixels for it."""
    import bpy

    if image.source == "FILE" and image.packed_file is None and not image.is_dirty:
        path = bpy.path.abspath(image.filepath, library=image.library)
        if path and os.path.isfile(path):
            return os.path.normpath(path), False
    if image.packed_file is not None and image.source == "FILE":
        ext = os.path.splitext(image.filepath)[1] or ".png"
        path = os.path.join(_output_folder(), _safe_name(image.name) + ext)
        with open(path, "wb") as f:
            f.write(image.packed_file.data)
        return path, False
    if not image.has_data or image.size[0] == 0 or image.size[1] == 0:
        return None, False
    # Generated or edited in Blender: its pixels as a PNG (8-bit for byte
    # images, exactly their stored values; 16-bit for float images).
    path = os.path.join(_output_folder(), _safe_name(image.name) + ".png")
    write_png(path, image)
    return path, bool(image.is_float)


def write_png(path, image):
    """The image's RGB pixels as a PNG (rows top-down, as PNG stores them)."""
    import numpy as np

    width, height = image.size
    channels = image.channels
    px = np.empty(width * height * channels, dtype=np.float32)
    image.pixels.foreach_get(px)
    px = px.reshape(height, width, channels)[::-1]
    rgb = px[..., :3] if channels >= 3 else np.repeat(px[..., :1], 3, axis=2)
    deep = bool(image.is_float)
    scale = 65535.0 if deep else 255.0
    values = np.clip(np.round(np.clip(rgb, 0.0, 1.0) * scale), 0, scale)
    data = values.astype(">u2" if deep else np.uint8).reshape(height, width * 3)
    raw = b"".join(b"\x00" + row.tobytes() for row in data)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 16 if deep else 8, 2, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) +
                chunk(b"IEND", b""))


_IDENTITY_ROWS = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def _mapping_socket(node, name, default):
    sock = node.inputs.get(name)
    if sock is None or not sock.enabled:
        return default, False
    return tuple(float(x) for x in sock.default_value), sock.is_linked


def _mapping_rows(node, warn):
    """The (u, v) transform a Mapping node makes of an image's UV lookup, as
    the scene format's uv_transform rows ((a, b, c), (d, e, f)): the node's
    3-D map with z = 0 in and x, y out, which is what a flat-projected Image
    Texture reads, so every Point, Texture and Vector mapping is exact
    (Blender's node: Point R(S v) + L, Texture S^-1 R^-1 (v - L), Vector
    R(S v); R the XYZ Euler rotation). The identity (warned) where it cannot
    be followed: a linked Location/Rotation/Scale, a Normal mapping, or a map
    that collapses the image onto a line."""
    import mathutils

    location, l_linked = _mapping_socket(node, "Location", (0.0, 0.0, 0.0))
    rotation, r_linked = _mapping_socket(node, "Rotation", (0.0, 0.0, 0.0))
    scale, s_linked = _mapping_socket(node, "Scale", (1.0, 1.0, 1.0))
    if l_linked or r_linked or s_linked:
        warn("its Mapping node '%s' takes its location, rotation or scale from other nodes, which Illum cannot "
             "follow: the texture is used untransformed" % node.name)
        return _IDENTITY_ROWS
    kind = getattr(node, "vector_type", "POINT")
    if kind == "NORMAL":
        warn("its Mapping node '%s' is of type Normal, which does not map texture coordinates: the texture is "
             "used untransformed" % node.name)
        return _IDENTITY_ROWS
    r = mathutils.Euler(rotation, "XYZ").to_matrix()
    s = mathutils.Matrix.Diagonal(scale)
    loc = mathutils.Vector(location)
    if kind == "TEXTURE":
        if any(abs(x) < 1e-12 for x in scale):
            warn("its Mapping node '%s' scales the texture by 0: the texture is used untransformed" % node.name)
            return _IDENTITY_ROWS
        linear = mathutils.Matrix.Diagonal([1.0 / x for x in scale]) @ r.transposed()
        offset = -(linear @ loc)
    else:
        linear = r @ s
        offset = loc if kind == "POINT" else mathutils.Vector((0.0, 0.0, 0.0))
    rows = ((linear[0][0], linear[0][1], offset[0]), (linear[1][0], linear[1][1], offset[1]))
    if abs(rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]) < 1e-12:
        warn("its Mapping node '%s' maps the texture onto a line (its scale or rotation leaves no area): the "
             "texture is used untransformed" % node.name)
        return _IDENTITY_ROWS
    return tuple(tuple(float(x) for x in row) for row in rows)


def _follow_vector(image_node, warn):
    """The uv_transform rows of the image node's Vector input: the identity
    when unlinked (the active UV map) or from a UV Map node, a Mapping
    node's map (_mapping_rows) on one of those."""
    sock = image_node.inputs.get("Vector")
    node = sock.links[0].from_node if sock is not None and sock.is_linked else None
    rows = _IDENTITY_ROWS
    if node is not None and node.type == "MAPPING":
        rows = _mapping_rows(node, warn)
        inner = node.inputs.get("Vector")
        node = inner.links[0].from_node if inner is not None and inner.is_linked else None
    if node is None:
        return rows
    if node.type == "UVMAP":
        if node.uv_map:
            warn("its UV Map node names '%s': Illum uses each mesh's active render UV map" % node.uv_map)
        return rows
    if node.type == "TEX_COORD":
        return rows
    warn("the texture's coordinates come from a '%s' node, which Illum cannot follow: the mesh's UV map is used"
         % node.name)
    return rows


# The Principled inputs followed through an Image Texture node (Blender 3.x
# and 4.x names), and the Illum texture each becomes.
_TEXTURE_INPUTS = (("Base Color", "kd"), ("Specular", "ks"), ("Specular IOR Level", "ks"),
                   ("Emission", "emission"), ("Emission Color", "emission"))


def _principled(material):
    node = _surface_node(material) if material is not None else None
    return node if node is not None and node.type == "BSDF_PRINCIPLED" else None


def _image_links(node):
    """(socket, Illum slot, Image Texture node) for each followed input linked from an Image Texture."""
    out = []
    for name, slot in _TEXTURE_INPUTS:
        sock = node.inputs.get(name)
        if sock is not None and sock.is_linked and sock.links[0].from_node.type == "TEX_IMAGE":
            out.append((sock, slot, sock.links[0].from_node))
    return out


def has_texture(material):
    """Whether an Image Texture node feeds one of the Principled inputs Illum follows."""
    node = _principled(material)
    return node is not None and bool(_image_links(node))


def _image_texture(image_node, sock, warn):
    """The (file, color space, wrap, uv_transform rows) of an Image Texture
    node feeding `sock`, or None (warned) when it cannot be used."""
    if image_node.image is None:
        warn("its Image Texture node '%s' has no image: the %s socket's own value is used"
             % (image_node.name, sock.name))
        return None
    if sock.links[0].from_socket.name != "Color":
        warn("its %s takes the %s output of '%s': Illum uses the image's colour"
             % (sock.name, sock.links[0].from_socket.name, image_node.name))
    if image_node.projection != "FLAT":
        warn("its Image Texture node '%s' uses %s projection: Illum maps images by UV (flat)"
             % (image_node.name, image_node.projection.lower()))
    if image_node.interpolation == "Closest":
        warn("its Image Texture node '%s' uses Closest interpolation: Illum filters the image (MIP-mapped, "
             "over each pixel's footprint)" % image_node.name)
    rows = _follow_vector(image_node, warn)
    image = image_node.image
    path, linear = image_file(image)
    if path is None:
        warn("the image '%s' has no pixels Blender can save (a missing file?): the %s socket's own value is used"
             % (image.name, sock.name))
        return None
    space = image.colorspace_settings.name
    # A float image's pixels written here are linear (Blender decoded them on
    # loading): raw; a file's are as its colour space says.
    color_space = capi.COLOR_SPACE_RAW if space in _RAW_SPACES or linear else capi.COLOR_SPACE_SRGB
    if image_node.extension not in _WRAPS:
        warn("its Image Texture node '%s' uses the %s extension: Illum repeats the image"
             % (image_node.name, image_node.extension.title()))
    return path, color_space, _WRAPS.get(image_node.extension, capi.WRAP_REPEAT), rows


def textures_of(material, warnings):
    """{Illum slot ("kd", "ks", "emission"): (file, color space, wrap, uv rows)} for
    the images linked into the Principled inputs Illum follows; warnings
    (strings naming the material) for every link it does not follow."""
    node = _principled(material)
    if node is None:
        return {}

    def warn(text):
        if warnings is not None:
            warnings.append("Material '%s': %s" % (material.name, text))

    followed = {name for name, _slot in _TEXTURE_INPUTS}
    for sock in node.inputs:
        if not sock.is_linked or sock.name == "Normal":
            continue
        source = sock.links[0].from_node
        if sock.name not in followed:
            why = (" (shininess is 2/r^4 - 2 of it, not a multiple of an image)" if sock.name == "Roughness" else "")
            warn("its %s input is linked to '%s', which Illum does not follow%s: the socket's own value is used"
                 % (sock.name, source.name, why))
        elif source.type != "TEX_IMAGE":
            warn("its %s comes from a '%s' node, which Illum cannot follow (only an Image Texture node): "
                 "the socket's own value is used" % (sock.name, source.name))
    out = {}
    for sock, slot, image_node in _image_links(node):
        if slot == "ks" and _clamp01(_input(node, "Metallic", default=0.0)) > 0.0:
            warn("its %s texture would scale a metal's base-coloured highlight too (ks is one colour): the "
                 "socket's own value is used" % sock.name)
            continue
        texture = _image_texture(image_node, sock, warn)
        if texture is not None:
            out[slot] = texture
    return out


def texture_of(material, warnings):
    """The (file, color space, wrap, uv rows) of the image linked into the Principled
    Base Color, or None."""
    return textures_of(material, warnings).get("kd")


def diffuse_weight(material):
    """(1 - metallic)(1 - transmission) of the material's Principled BSDF:
    kd over the base colour."""
    node = _principled(material)
    if node is None:
        return 1.0
    metallic = _clamp01(_input(node, "Metallic", default=0.0))
    transmission = _clamp01(_input(node, "Transmission", "Transmission Weight", default=0.0))
    return (1.0 - metallic) * (1.0 - transmission)


def with_texture(values, weight):
    """The values with the image as the base colour: kd is the diffuse
    weight in white (the image multiplies it), tint and reflect colour white."""
    out = dict(values)
    white = (1.0, 1.0, 1.0)
    out["kd"] = (weight,) * 3
    out["ka"] = out["kd"]
    out["use_ka"] = False
    if values["transmit"] > 0.0:
        out["tint"] = white
    if values["reflect"] > 0.0:
        out["reflect_color"] = white
    return out


def with_textures(material, values, textures):
    """The values with each followed image standing for its socket: kd as
    with_texture; ks = (1 - roughness) in white for a Specular map (the
    image is the Specular value, metallic 0); emission = the strength in
    white for an Emission Color map."""
    out = with_texture(values, diffuse_weight(material)) if "kd" in textures else dict(values)
    node = _principled(material)
    if "ks" in textures:
        out["ks"] = (1.0 - _clamp01(_input(node, "Roughness", default=0.5)),) * 3
    if "emission" in textures:
        out["emission"] = (max(float(_input(node, "Emission Strength", default=1.0)), 0.0),) * 3
    return out


def export_material(material, warnings=None):
    name = material.name if material is not None else DEFAULT_NAME
    textures = textures_of(material, warnings)
    values = with_textures(material, material_values(material), textures)
    d = material_desc(name, values)
    for slot, (path, color_space, wrap, rows) in textures.items():
        desc = getattr(d, slot + "_texture")
        desc.file = path.encode("utf-8")
        desc.color_space = color_space
        desc.wrap = wrap
        if rows != _IDENTITY_ROWS:
            transform = getattr(d, slot + "_uv_transform")
            transform.set = 1
            transform.m[:] = [x for row in rows for x in row]
    return d
