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
"""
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


def export_material(material):
    name = material.name if material is not None else DEFAULT_NAME
    return material_desc(name, material_values(material))
