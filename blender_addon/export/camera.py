# SPDX-License-Identifier: MIT
"""Cameras: a Blender camera object, or the 3D viewport's view, as an
IllumCameraDesc.

Perspective: Illum takes the vertical field of view. With sensor fit
HORIZONTAL (or AUTO on a landscape frame) the sensor width spans the image
width: fov_x = 2 atan(sensor_width / (2 lens)), then
tan(fov_y / 2) = tan(fov_x / 2) * height / width. With VERTICAL (or AUTO on a
portrait frame) the sensor spans the height: fov_y = 2 atan(sensor / (2 lens)),
the sensor being sensor_height for VERTICAL and sensor_width for AUTO.
Orthographic: Ortho Scale spans the same fitted dimension, so
ortho_height = scale, or scale * height / width when it spans the width.
Clip Start/End become near/far. The camera's scale is removed (Illum's camera
is rigid). Lens shift needs an off-axis projection, which scene format 1 does
not have: a non-zero shift is ignored with a warning. Pixel aspect other than
1 is likewise ignored with a warning.
"""
import math

from mathutils import Matrix

from .. import capi


def resolution(render):
    s = render.resolution_percentage / 100.0
    return max(int(render.resolution_x * s), 1), max(int(render.resolution_y * s), 1)


def rigid(matrix):
    loc, rot, _scale = matrix.decompose()
    return Matrix.Translation(loc) @ rot.to_matrix().to_4x4()


def matrix16(matrix):
    return [matrix[r][c] for r in range(4) for c in range(4)]


def _fits_width(cam, width, height):
    if cam.sensor_fit == "HORIZONTAL":
        return True
    if cam.sensor_fit == "VERTICAL":
        return False
    return width >= height


def camera_desc(cam_object, width, height, warnings):
    """The scene camera (an evaluated Object of type CAMERA) at width x height."""
    cam = cam_object.data
    d = capi.camera_desc()
    d.width, d.height = width, height
    d.world_from_camera[:] = matrix16(rigid(cam_object.matrix_world))
    fits_width = _fits_width(cam, width, height)
    if cam.type == "ORTHO":
        d.orthographic = 1
        d.ortho_height = cam.ortho_scale * (height / width if fits_width else 1.0)
    else:
        if cam.type == "PANO":
            warnings.append("%s: panoramic cameras are exported as perspective ones" % cam_object.name)
        d.orthographic = 0
        if fits_width:
            half_x = math.atan(cam.sensor_width / (2.0 * cam.lens))
            d.fov_y = math.degrees(2.0 * math.atan(math.tan(half_x) * height / width))
        else:
            sensor = cam.sensor_height if cam.sensor_fit == "VERTICAL" else cam.sensor_width
            d.fov_y = math.degrees(2.0 * math.atan(sensor / (2.0 * cam.lens)))
    d.near_clip = cam.clip_start
    d.far_clip = cam.clip_end
    if cam.shift_x != 0.0 or cam.shift_y != 0.0:
        warnings.append("%s: lens shift is not supported by the scene format and is ignored" % cam_object.name)
    return d


def view_camera_desc(region_data, width, height):
    """The viewport's own view: the projection is read from the window matrix
    (OpenGL-style: P[1][1] = 1/tan(fov_y/2) in perspective, 2/height in
    orthographic; near and far from P[2][2] and P[2][3]). An off-centre
    projection (a zoomed camera view) is drawn centred."""
    d = capi.camera_desc()
    d.width, d.height = max(width, 1), max(height, 1)
    world_from_view = rigid(region_data.view_matrix.inverted())
    p = region_data.window_matrix
    a, b = p[2][2], p[2][3]
    if abs(p[3][3]) > 0.5:  # orthographic: the last row is (0,0,0,1)
        d.orthographic = 1
        d.ortho_height = 2.0 / p[1][1]
        # z_ndc = a z + b with a = -2/(f-n), b = -(f+n)/(f-n)
        near, far = (1.0 + b) / a, (b - 1.0) / a
        if near <= 0.0:
            # Blender's orthographic views clip symmetrically about the view
            # point; Illum needs near > 0, so the eye backs away along +Z.
            back = 1e-3 - near
            world_from_view = world_from_view @ Matrix.Translation((0.0, 0.0, back))
            near, far = near + back, far + back
    else:
        d.orthographic = 0
        d.fov_y = math.degrees(2.0 * math.atan(1.0 / p[1][1]))
        # a = -(f+n)/(f-n), b = -2fn/(f-n)
        near, far = b / (a - 1.0), b / (a + 1.0)
        near = max(near, 1e-4)
    if far <= near:
        far = near * 1e4
    d.world_from_camera[:] = matrix16(world_from_view)
    d.near_clip, d.far_clip = near, far
    return d
