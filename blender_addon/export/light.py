# SPDX-License-Identifier: MIT
"""Lights: Blender's point, sun and spot lights as Illum lights.

  POINT -> point, SUN -> directional, SPOT -> spot; AREA -> point at the
  area light's centre (Illum has no area lights; reported as a warning).
  position  = the light's world location
  direction = the light's world -Z axis (Blender lights shine down local -Z)
  color     = the light's colour * Illum intensity (Phong's Ip)
  cutoff    = Spot Size / 2 (the cone half-angle), unless set by hand
  exponent  = from Spot Blend b: Blender softens the edge with a smoothstep
              that reaches half strength at cos t_half = c + (1 - c) b / 2,
              c the cosine of the cutoff; the exponent e makes OpenGL's
              cos^e fall to 1/2 at that same angle: e = ln(1/2) / ln(cos t_half).
              Blend 0 (a hard edge, as in Blender) gives e = 0.
Blender's Power (watts) has no counterpart in Illum's [0,1] intensities and is
not used. A colour above 1 is clamped to the format's range with a warning.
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
    elif light.type == "SPOT":
        d.type = capi.LIGHT_SPOT
    else:
        d.type = capi.LIGHT_POINT
        if light.type == "AREA":
            warnings.append("%s: area lights are exported as point lights" % name)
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
    d.eye_space = 1 if p.eye_space else 0
    return d
