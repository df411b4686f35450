# SPDX-License-Identifier: MIT
"""Lights: Blender's point, sun, spot and area lights as Illum lights.

  POINT -> point, SUN -> directional, SPOT -> spot, AREA -> spot with cutoff
  90 and exponent 1: OpenGL's cos^1 spot factor is the Lambertian emitter's
  cos-weighted intensity that a Blender area light has (none behind it).
  position  = the light's world location
  direction = the light's world -Z axis (Blender lights shine down local -Z)
  color     = the light's colour * Illum intensity (Phong's Ip)
  cutoff    = Spot Size / 2 (the cone half-angle), unless set by hand
  exponent  = from Spot Blend b: Blender softens the edge with a smoothstep
              that reaches half strength at cos t_half = c + (1 - c) b / 2,
              c the cosine of the cutoff; the exponent e makes OpenGL's
              cos^e fall to 1/2 at that same angle: e = ln(1/2) / ln(cos t_half).
              Blend 0 (a hard edge, as in Blender) gives e = 0.
  area      = (soft shadows, "Soft Shadows" on) the light's surface in world
              units, centred on its location:
              AREA Square / Rectangle -> rectangle, u = Size (Size X) along the
                light's local X axis, v = Size (Size Y) along local Y, both
                scaled by the object's transform as Blender does;
              AREA Disk / Ellipse -> disk, u and v those diameters;
              POINT, SPOT with Radius r > 0 -> a disk of diameter 2 r across
                the light's local X and Y axes (for a spot: across its beam;
                a point light's sphere is seen as such a disk from below).
              Ray tracing softens the shadow with render.area_samples^2
              feelers; the raster methods and radiosity light from the centre.
Blender's Power (watts) has no counterpart in Illum's [0,1] intensities and is
not used; nor is an area light's Spread (Illum's emits over the hemisphere).
A colour above 1 is clamped to the format's range with a warning.
"""
import math

from .. import capi


def spot_exponent(spot_size, spot_blend):
    """The mapping above; spot_size in radians (the full cone angle)."""
    if spot_blend <= 0.0:
        return 0.0
    c = math.cos(spot_size / 2.0)
    t_half = c + (1.0 - c) * min(spot_blend, 1.0) / 2.0
    if t_half >= 1.0 or t_half <= 0.0:
        return 0.0
    return math.log(0.5) / math.log(t_half)


def _axis(matrix):
    d = -matrix.col[2].xyz
    length = d.length
    return tuple(d / length) if length > 0 else (0.0, 0.0, -1.0)


def _unit_axis(matrix, column):
    a = matrix.col[column].xyz
    return a / a.length if a.length > 0 else a


def light_area(light, matrix):
    """(shape, u, v) of the light's surface, or None: the mapping above."""
    if light.type == "AREA":
        size_x = light.size
        size_y = light.size if light.shape in ("SQUARE", "DISK") else light.size_y
        u = matrix.col[0].xyz * size_x
        v = matrix.col[1].xyz * size_y
        shape = capi.AREA_DISK if light.shape in ("DISK", "ELLIPSE") else capi.AREA_RECTANGLE
    elif light.type in ("POINT", "SPOT") and light.shadow_soft_size > 0.0:
        diameter = 2.0 * light.shadow_soft_size
        u = _unit_axis(matrix, 0) * diameter
        v = _unit_axis(matrix, 1) * diameter
        shape = capi.AREA_DISK
    else:
        return None
    if u.cross(v).length <= 0.0:
        return None  # a zero size: a point
    return shape, tuple(u), tuple(v)


def _clamped_rgb(values, what, warnings):
    out = tuple(min(max(float(v), 0.0), 1.0) for v in values[:3])
    if any(abs(a - float(b)) > 0 for a, b in zip(out, values[:3])):
        warnings.append("%s: colour %s clamped to [0,1]" % (what, tuple(round(float(v), 4) for v in values[:3])))
    return out


def light_desc(light, matrix, name, warnings):
    """An IllumLightDesc for a Blender Light datablock placed at `matrix`."""
    p = light.illum
    d = capi.light_desc()
    if light.type == "SUN":
        d.type = capi.LIGHT_DIRECTIONAL
    elif light.type in ("SPOT", "AREA"):
        d.type = capi.LIGHT_SPOT
    else:
        d.type = capi.LIGHT_POINT
    d.position[:] = tuple(matrix.translation)
    d.direction[:] = _axis(matrix)
    color = _clamped_rgb(light.color, name, warnings)
    d.color[:] = tuple(c * p.intensity for c in color)
    d.ambient[:] = tuple(p.ambient)
    if p.use_separate_colors:
        d.has_diffuse, d.has_specular = 1, 1
        d.diffuse[:] = tuple(p.diffuse)
        d.specular[:] = tuple(p.specular)
    d.attenuation[:] = tuple(p.attenuation)
    d.falloff = capi.FALLOFF_LINEAR if p.falloff == "LINEAR" else capi.FALLOFF_NONE
    if light.type == "SPOT":
        if p.use_blender_spot:
            d.cutoff = min(math.degrees(light.spot_size) / 2.0, 90.0)
            d.exponent = spot_exponent(light.spot_size, light.spot_blend)
        else:
            d.cutoff = p.cutoff
            d.exponent = p.exponent
    elif light.type == "AREA":
        d.cutoff, d.exponent = 90.0, 1.0
    d.eye_space = 1 if p.eye_space else 0
    area = light_area(light, matrix) if p.use_soft_shadows else None
    if area is not None:
        if p.eye_space:
            warnings.append("%s: a light that moves with the camera has no area in Illum: exported as a point "
                            "(hard shadows)" % name)
        else:
            d.area_shape, d.area_u[:], d.area_v[:] = area
    return d
