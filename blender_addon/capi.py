# SPDX-License-Identifier: MIT
"""The one place that loads libillum.so (ctypes).

Mirrors plugin/include/illum/illum.h exactly: every struct below has the
header's fields in the header's order. Structs are always filled by the
library's illum_init_* first (so defaults come from the library, not from a
copy here), and their struct_size is checked against ours. Every status other
than ILLUM_STATUS_OK becomes an IllumError carrying illum_get_last_error().

No other module of the add-on imports ctypes or touches the library.
"""
import ctypes
import os
import sys
import threading

# ---- enums (numeric values fixed forever by the header) --------------------

STATUS_OK = 0
STATUS_INVALID_ARGUMENT = 1
STATUS_PARSE_ERROR = 2
STATUS_IO_ERROR = 3
STATUS_OUT_OF_MEMORY = 4
STATUS_CANCELLED = 5
STATUS_UNSUPPORTED = 6
STATUS_INTERNAL = 7
STATUS_INVALID_HANDLE = 8
STATUS_NOT_CONVERGED = 9  # the radiosity solve stopped at its iteration limit; the result is written

STATUS_NAMES = {
    0: "ok",
    1: "invalid argument",
    2: "parse error",
    3: "I/O error",
    4: "out of memory",
    5: "cancelled",
    6: "unsupported",
    7: "internal error",
    8: "invalid handle",
    9: "not converged",
}

METHOD_DEFAULT, METHOD_RASTER, METHOD_RAYTRACE, METHOD_RADIOSITY = -1, 0, 1, 2
MODEL_DEFAULT, MODEL_PHONG, MODEL_OPENGL = -1, 0, 1
SHADING_DEFAULT, SHADING_FLAT, SHADING_GOURAUD, SHADING_PHONG = -1, 0, 1, 2
LIGHT_POINT, LIGHT_DIRECTIONAL, LIGHT_SPOT = 0, 1, 2
FALLOFF_NONE, FALLOFF_LINEAR = 0, 1
AREA_NONE, AREA_RECTANGLE, AREA_DISK = 0, 1, 2
ROWS_TOP_DOWN, ROWS_BOTTOM_UP = 0, 1
PNG_SRGB, PNG_LINEAR = 0, 1

METHODS = {"RASTER": METHOD_RASTER, "RAYTRACE": METHOD_RAYTRACE, "RADIOSITY": METHOD_RADIOSITY}
MODELS = {"PHONG": MODEL_PHONG, "OPENGL": MODEL_OPENGL}
SHADINGS = {"FLAT": SHADING_FLAT, "GOURAUD": SHADING_GOURAUD, "PHONG": SHADING_PHONG}
RADIOSITY_TWO_PASS, RADIOSITY_GOURAUD = 0, 1
RADIOSITY_DISPLAYS = {"TWO_PASS": RADIOSITY_TWO_PASS, "GOURAUD": RADIOSITY_GOURAUD}

# ---- structs (field for field as in illum.h) --------------------------------

_f3 = ctypes.c_float * 3
_f16 = ctypes.c_float * 16
_u32p = ctypes.POINTER(ctypes.c_uint32)
_f32p = ctypes.POINTER(ctypes.c_float)


class CameraDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("orthographic", ctypes.c_int32),
        ("world_from_camera", _f16),
        ("fov_y", ctypes.c_float),
        ("ortho_height", ctypes.c_float),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
        ("near_clip", ctypes.c_float),
        ("far_clip", ctypes.c_float),
    ]


class WorldDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("ambient", _f3),
        ("background", _f3),
    ]


class TextureDesc(ctypes.Structure):
    _fields_ = [
        ("file", ctypes.c_char_p),
        ("color_space", ctypes.c_int32),
        ("wrap", ctypes.c_int32),
    ]


class UvTransform(ctypes.Structure):
    _fields_ = [
        ("set", ctypes.c_int32),
        ("m", ctypes.c_float * 6),
    ]


COLOR_SPACE_SRGB, COLOR_SPACE_RAW = 0, 1
WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR = 0, 1, 2


class MaterialDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("kd", _f3),
        ("ks", _f3),
        ("n", ctypes.c_float),
        ("has_ka", ctypes.c_int32),
        ("ka", _f3),
        ("emission", _f3),
        ("reflect", ctypes.c_float),
        ("transmit", ctypes.c_float),
        ("ior", ctypes.c_float),
        ("tint", _f3),
        ("fresnel", ctypes.c_int32),
        ("has_reflect_color", ctypes.c_int32),
        ("reflect_color", _f3),
        ("kd_texture", TextureDesc),
        ("ks_texture", TextureDesc),
        ("n_texture", TextureDesc),
        ("emission_texture", TextureDesc),
        ("kd_uv_transform", UvTransform),
        ("ks_uv_transform", UvTransform),
        ("n_uv_transform", UvTransform),
        ("emission_uv_transform", UvTransform),
    ]


class LightDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("type", ctypes.c_int32),
        ("position", _f3),
        ("direction", _f3),
        ("color", _f3),
        ("ambient", _f3),
        ("has_diffuse", ctypes.c_int32),
        ("diffuse", _f3),
        ("has_specular", ctypes.c_int32),
        ("specular", _f3),
        ("attenuation", _f3),
        ("falloff", ctypes.c_int32),
        ("cutoff", ctypes.c_float),
        ("exponent", ctypes.c_float),
        ("eye_space", ctypes.c_int32),
        ("area_shape", ctypes.c_int32),
        ("area_u", _f3),
        ("area_v", _f3),
    ]


class MeshDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("world_from_object", _f16),
        ("positions", _f32p),
        ("vertex_count", ctypes.c_uint32),
        ("triangles", _u32p),
        ("triangle_count", ctypes.c_uint32),
        ("normals", _f32p),
        ("materials", _u32p),
        ("material_count", ctypes.c_uint32),
        ("material_indices", _u32p),
        ("uvs", _f32p),
    ]


class RenderSettings(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("method", ctypes.c_int32),
        ("model", ctypes.c_int32),
        ("shading", ctypes.c_int32),
        ("local_viewer", ctypes.c_int32),
        ("two_sided", ctypes.c_int32),
        ("samples", ctypes.c_uint32),
        ("max_depth", ctypes.c_uint32),
        ("threads", ctypes.c_uint32),
        ("radiosity_max_patch_size", ctypes.c_float),
        ("radiosity_tolerance", ctypes.c_float),
        ("area_samples", ctypes.c_uint32),
        ("radiosity_display", ctypes.c_int32),
        ("radiosity_max_iterations", ctypes.c_uint32),
        ("radiosity_link_error", ctypes.c_float),
        ("radiosity_max_levels", ctypes.c_uint32),
        ("radiosity_cluster_distance", ctypes.c_float),
        ("radiosity_visibility_rays", ctypes.c_uint32),
    ]


class SceneInfo(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("object_count", ctypes.c_uint32),
        ("material_count", ctypes.c_uint32),
        ("light_count", ctypes.c_uint32),
        ("vertex_count", ctypes.c_uint64),
        ("triangle_count", ctypes.c_uint64),
        ("degenerate_triangle_count", ctypes.c_uint64),
        ("bounds_min", _f3),
        ("bounds_max", _f3),
    ]


# typedef int (*IllumProgressFn)(void* user_data, float fraction);
ProgressFn = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_float)


class RenderOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("row_order", ctypes.c_int32),
        ("progress", ProgressFn),
        ("user_data", ctypes.c_void_p),
        ("cancel_flag", ctypes.POINTER(ctypes.c_int32)),
        ("method", ctypes.c_int32),
        ("model", ctypes.c_int32),
        ("shading", ctypes.c_int32),
        ("samples", ctypes.c_uint32),
        ("threads", ctypes.c_uint32),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
        ("region_x", ctypes.c_uint32),
        ("region_y", ctypes.c_uint32),
        ("region_width", ctypes.c_uint32),
        ("region_height", ctypes.c_uint32),
    ]


# ---- passes (illum.h "passes"; issue 15) --------------------------------------

(PASS_EMISSION, PASS_AMBIENT, PASS_DIFFUSE, PASS_SPECULAR, PASS_REFLECTION, PASS_TRANSMISSION, PASS_BACKGROUND,
 PASS_DIRECT, PASS_INDIRECT, PASS_DEPTH, PASS_NORMAL, PASS_OBJECT_INDEX, PASS_MATERIAL_INDEX) = range(13)
PASS_COUNT = 13


class PassInfo(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("channels", ctypes.c_uint32),
        ("methods", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
    ]


class PassBuffer(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("pass", ctypes.c_int32),
        ("values", ctypes.POINTER(ctypes.c_float)),
        ("float_count", ctypes.c_size_t),
    ]


# ---- end of passes --------------------------------------------------------------


# ---- instances (illum.h "instances"; issue 15) ----------------------------------


class InstanceDesc(ctypes.Structure):
    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("shared_mesh", ctypes.c_uint32),
        ("world_from_object", _f16),
        ("materials", _u32p),
        ("material_count", ctypes.c_uint32),
    ]


# ---- end of instances -----------------------------------------------------------


# ---- errors -----------------------------------------------------------------


class IllumError(Exception):
    """A failed library call: .status is the IllumStatus, str() the library's message."""

    def __init__(self, status, message, call=""):
        self.status = status
        self.call = call
        self.message = message or STATUS_NAMES.get(status, "status %d" % status)
        super().__init__(self.message)

    @property
    def unsupported(self):
        return self.status == STATUS_UNSUPPORTED

    @property
    def cancelled(self):
        return self.status == STATUS_CANCELLED


class LibraryNotFound(IllumError):
    def __init__(self, message):
        super().__init__(STATUS_IO_ERROR, message, "load")


# ---- loading ----------------------------------------------------------------

_lock = threading.Lock()
_lib = None
_lib_path = None
_preference_path = ""  # set by the add-on preferences


def set_preference_path(path):
    """The library chosen in the add-on preferences (empty: the shipped one)."""
    global _preference_path
    _preference_path = path or ""


def candidate_paths():
    """Where the library is looked for, in order: $ILLUM_LIBRARY, the add-on
    preference, the copy shipped inside the add-on (lib/libillum.so)."""
    here = os.path.dirname(os.path.abspath(__file__))
    name = {"win32": "illum.dll", "darwin": "libillum.dylib"}.get(sys.platform, "libillum.so")
    paths = []
    env = os.environ.get("ILLUM_LIBRARY", "")
    if env:
        paths.append(env)
    if _preference_path:
        paths.append(bpy_abspath(_preference_path))
    paths.append(os.path.join(here, "lib", name))
    return paths


def bpy_abspath(path):
    try:
        import bpy

        return bpy.path.abspath(path)
    except ImportError:
        return path


def declarations():
    """{name: (restype, argtypes)} of every function in illum.h, in the
    header's order (tests/blender/test_capi.py checks it against the header)."""
    c = ctypes
    S = c.c_int  # IllumStatus is a C enum: int-sized
    H = c.c_void_p
    return {
        "illum_get_version": (c.c_uint32, []),
        "illum_get_last_error": (c.c_char_p, []),
        "illum_set_memory_limit": (S, [c.c_uint64]),
        "illum_get_memory_limit": (S, [c.POINTER(c.c_uint64)]),
        "illum_new_scene": (S, [c.POINTER(H)]),
        "illum_load_scene": (S, [c.c_char_p, c.POINTER(H)]),
        "illum_new_default_scene": (S, [c.POINTER(H)]),
        "illum_release_scene": (S, [H]),
        "illum_save_scene": (S, [H, c.c_char_p, c.c_int]),
        "illum_init_camera_desc": (None, [c.POINTER(CameraDesc)]),
        "illum_init_world_desc": (None, [c.POINTER(WorldDesc)]),
        "illum_init_material_desc": (None, [c.POINTER(MaterialDesc)]),
        "illum_init_light_desc": (None, [c.POINTER(LightDesc)]),
        "illum_init_mesh_desc": (None, [c.POINTER(MeshDesc)]),
        "illum_init_render_settings": (None, [c.POINTER(RenderSettings)]),
        "illum_init_scene_info": (None, [c.POINTER(SceneInfo)]),
        "illum_set_camera": (S, [H, c.POINTER(CameraDesc)]),
        "illum_get_camera": (S, [H, c.POINTER(CameraDesc)]),
        "illum_set_world": (S, [H, c.POINTER(WorldDesc)]),
        "illum_set_render_settings": (S, [H, c.POINTER(RenderSettings)]),
        "illum_get_render_settings": (S, [H, c.POINTER(RenderSettings)]),
        "illum_add_material": (S, [H, c.POINTER(MaterialDesc), c.POINTER(c.c_uint32)]),
        "illum_add_light": (S, [H, c.POINTER(LightDesc), c.POINTER(c.c_uint32)]),
        "illum_add_mesh": (S, [H, c.POINTER(MeshDesc), c.POINTER(c.c_uint32)]),
        "illum_set_material": (S, [H, c.c_uint32, c.POINTER(MaterialDesc)]),
        "illum_get_material": (S, [H, c.c_uint32, c.POINTER(MaterialDesc)]),
        "illum_set_light": (S, [H, c.c_uint32, c.POINTER(LightDesc)]),
        "illum_set_mesh_transform": (S, [H, c.c_uint32, c.POINTER(c.c_float)]),
        "illum_set_mesh": (S, [H, c.c_uint32, c.POINTER(MeshDesc)]),
        "illum_get_scene_info": (S, [H, c.POINTER(SceneInfo)]),
        "illum_init_render_options": (None, [c.POINTER(RenderOptions)]),
        "illum_render_image": (S, [H, c.POINTER(RenderOptions), c.POINTER(c.c_float), c.c_size_t]),
        "illum_get_vertex_radiosity": (S, [H, c.c_uint32, c.POINTER(c.c_float), c.c_size_t]),
        "illum_write_image": (S, [c.c_char_p, c.POINTER(c.c_float), c.c_uint32, c.c_uint32, c.c_int32]),
        # passes
        "illum_get_pass_info": (S, [c.c_int32, c.POINTER(PassInfo)]),
        "illum_init_pass_buffer": (None, [c.POINTER(PassBuffer)]),
        "illum_render_passes": (S, [H, c.POINTER(RenderOptions), c.POINTER(c.c_float), c.c_size_t,
                                    c.POINTER(PassBuffer), c.c_uint32]),
        # instances
        "illum_add_shared_mesh": (S, [H, c.POINTER(MeshDesc), c.POINTER(c.c_uint32)]),
        "illum_init_instance_desc": (None, [c.POINTER(InstanceDesc)]),
        "illum_add_instances": (S, [H, c.POINTER(InstanceDesc), c.c_uint32, c.POINTER(c.c_uint32)]),
    }


def _declare(lib):
    """Sets every function's types; returns the names the library lacks."""
    missing = []
    for name, (restype, argtypes) in declarations().items():
        try:
            fn = getattr(lib, name)
        except AttributeError:
            missing.append(name)
            continue
        fn.restype = restype
        fn.argtypes = argtypes
    return missing


def library():
    """The loaded library (loaded on first use). Raises LibraryNotFound with
    every place that was tried."""
    global _lib, _lib_path
    with _lock:
        if _lib is not None:
            return _lib
        tried = []
        for path in candidate_paths():
            if not os.path.isfile(path):
                tried.append("%s (no such file)" % path)
                continue
            try:
                lib = ctypes.CDLL(path)
            except OSError as e:
                tried.append("%s (%s)" % (path, e))
                continue
            missing = _declare(lib)
            if missing:
                tried.append("%s (not an Illum library: no %s)" % (path, ", ".join(missing)))
                continue
            _lib, _lib_path = lib, path
            return _lib
        raise LibraryNotFound("libillum could not be loaded; tried: " + "; ".join(tried))


def library_path():
    library()
    return _lib_path


def available():
    try:
        library()
        return True
    except IllumError:
        return False


def version():
    v = library().illum_get_version()
    return (v >> 16) & 0xFF, (v >> 8) & 0xFF, v & 0xFF


def last_error():
    msg = library().illum_get_last_error()
    return msg.decode("utf-8", "replace") if msg else ""


def check(status, call=""):
    """Turns a status into an IllumError with the library's message."""
    if status != STATUS_OK:
        raise IllumError(status, last_error(), call)


def _call(name, *args):
    check(getattr(library(), name)(*args), name)


# ---- description structs ----------------------------------------------------

# Room past our struct for a newer library whose struct has grown (the header
# promises later versions only append fields): its init may write that far,
# and its calls read that far.
_SLACK = 512


def _new_desc(cls, init_name):
    """A struct filled with the library's defaults.

    A library older than the add-on (its struct smaller than ours) cannot take
    our fields: an error. A newer one may have appended fields: the struct
    lives in a buffer with room for them, keeps the library's struct_size and
    the defaults its init wrote there (illum.h: a smaller struct_size than the
    library's sizeof is rejected, so ours must not replace it)."""
    ours = ctypes.sizeof(cls)
    storage = ctypes.create_string_buffer(ours + _SLACK)
    desc = cls.from_buffer(storage)
    desc._storage = storage  # keep the memory alive with the struct
    getattr(library(), init_name)(ctypes.byref(desc))
    if desc.struct_size < ours:
        raise IllumError(
            STATUS_UNSUPPORTED,
            "%s: the library's struct is %d bytes, this add-on's is %d: the library is older than the add-on"
            % (cls.__name__, desc.struct_size, ours),
            init_name,
        )
    if desc.struct_size > ours + _SLACK:
        raise IllumError(
            STATUS_UNSUPPORTED,
            "%s: the library's struct is %d bytes, more than this add-on can hold (%d)"
            % (cls.__name__, desc.struct_size, ours + _SLACK),
            init_name,
        )
    return desc


def camera_desc():
    return _new_desc(CameraDesc, "illum_init_camera_desc")


def world_desc():
    return _new_desc(WorldDesc, "illum_init_world_desc")


def material_desc():
    return _new_desc(MaterialDesc, "illum_init_material_desc")


def light_desc():
    return _new_desc(LightDesc, "illum_init_light_desc")


def mesh_desc():
    return _new_desc(MeshDesc, "illum_init_mesh_desc")


def instance_desc():
    return _new_desc(InstanceDesc, "illum_init_instance_desc")


def render_settings():
    return _new_desc(RenderSettings, "illum_init_render_settings")


def render_options():
    return _new_desc(RenderOptions, "illum_init_render_options")


class CancelFlag:
    """The int32 the library polls while rendering (IllumRenderOptions.cancel_flag):
    set() from any thread cancels the render in flight."""

    def __init__(self):
        self._flag = ctypes.c_int32(0)

    def set(self):
        self._flag.value = 1

    def is_set(self):
        return self._flag.value != 0

    @property
    def value(self):
        return self._flag.value

    def attach(self, options):
        options.cancel_flag = ctypes.pointer(self._flag)


def float_ptr(array):
    """A float* into a C-contiguous numpy float32 array (no copy)."""
    assert array.dtype.itemsize == 4 and array.flags["C_CONTIGUOUS"]
    return array.ctypes.data_as(_f32p)


def uint32_ptr(array):
    """A uint32_t* into a C-contiguous numpy (u)int32 array (no copy)."""
    assert array.dtype.itemsize == 4 and array.flags["C_CONTIGUOUS"]
    return array.ctypes.data_as(_u32p)


# ---- scenes -----------------------------------------------------------------


class Scene:
    """An IllumScene handle. Released by close() or when garbage collected."""

    def __init__(self, handle):
        self._handle = ctypes.c_void_p(handle)

    @classmethod
    def new(cls):
        h = ctypes.c_void_p()
        _call("illum_new_scene", ctypes.byref(h))
        return cls(h.value)

    @classmethod
    def default(cls):
        h = ctypes.c_void_p()
        _call("illum_new_default_scene", ctypes.byref(h))
        return cls(h.value)

    @classmethod
    def load(cls, path):
        h = ctypes.c_void_p()
        _call("illum_load_scene", os.fsencode(path), ctypes.byref(h))
        return cls(h.value)

    @property
    def handle(self):
        if not self._handle:
            raise IllumError(STATUS_INVALID_HANDLE, "the scene has been released", "handle")
        return self._handle

    def close(self):
        if self._handle:
            h, self._handle = self._handle, None
            if _lib is not None:
                _lib.illum_release_scene(h)

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def save(self, path, binary_buffers=True):
        _call("illum_save_scene", self.handle, os.fsencode(path), 1 if binary_buffers else 0)

    def set_camera(self, desc):
        _call("illum_set_camera", self.handle, ctypes.byref(desc))

    def camera(self):
        desc = camera_desc()
        _call("illum_get_camera", self.handle, ctypes.byref(desc))
        return desc

    def set_world(self, desc):
        _call("illum_set_world", self.handle, ctypes.byref(desc))

    def set_render_settings(self, settings):
        _call("illum_set_render_settings", self.handle, ctypes.byref(settings))

    def render_settings(self):
        s = render_settings()
        _call("illum_get_render_settings", self.handle, ctypes.byref(s))
        return s

    def add_material(self, desc):
        i = ctypes.c_uint32()
        _call("illum_add_material", self.handle, ctypes.byref(desc), ctypes.byref(i))
        return i.value

    def set_material(self, index, desc):
        _call("illum_set_material", self.handle, index, ctypes.byref(desc))

    def material(self, index):
        """Material `index` as a MaterialDesc (its name is not handed out: None)."""
        desc = material_desc()
        _call("illum_get_material", self.handle, index, ctypes.byref(desc))
        return desc

    def add_light(self, desc):
        i = ctypes.c_uint32()
        _call("illum_add_light", self.handle, ctypes.byref(desc), ctypes.byref(i))
        return i.value

    def set_light(self, index, desc):
        _call("illum_set_light", self.handle, index, ctypes.byref(desc))

    def add_mesh(self, desc):
        i = ctypes.c_uint32()
        _call("illum_add_mesh", self.handle, ctypes.byref(desc), ctypes.byref(i))
        return i.value

    def add_shared_mesh(self, desc):
        """A mesh that instances show (illum_add_shared_mesh): desc's name and
        arrays; its transform and materials are not used. Returns its index."""
        i = ctypes.c_uint32()
        _call("illum_add_shared_mesh", self.handle, ctypes.byref(desc), ctypes.byref(i))
        return i.value

    def add_instances(self, descs):
        """Adds the InstanceDesc array `descs` (a ctypes array) in one call;
        returns the object index of the first."""
        first = ctypes.c_uint32()
        _call("illum_add_instances", self.handle, descs, len(descs), ctypes.byref(first))
        return first.value

    def set_mesh_transform(self, index, matrix16):
        m = (ctypes.c_float * 16)(*matrix16)
        _call("illum_set_mesh_transform", self.handle, index, m)

    def set_mesh(self, index, desc):
        """Replaces mesh `index` with what add_mesh(desc) would add (desc.name
        may be None to keep the name). An edit: a render of this scene in
        flight on another thread returns cancelled."""
        _call("illum_set_mesh", self.handle, index, ctypes.byref(desc))

    def info(self):
        info = _new_desc(SceneInfo, "illum_init_scene_info")
        _call("illum_get_scene_info", self.handle, ctypes.byref(info))
        return info

    def render(self, rgba, options):
        """Renders into `rgba`, a C-contiguous float32 numpy array of
        width*height*4 values, which the library writes directly."""
        _call("illum_render_image", self.handle, ctypes.byref(options), float_ptr(rgba), rgba.size)

    def render_passes(self, rgba, options, passes):
        """render() and, in the same render, the passes of `passes`, a dict
        {IllumPass: float32 numpy array of width*height*channels values}
        (pass_info gives the channels), which the library writes directly."""
        buffers = (PassBuffer * max(1, len(passes)))()
        for i, (pass_id, values) in enumerate(passes.items()):
            library().illum_init_pass_buffer(ctypes.byref(buffers[i]))
            buffers[i].values = float_ptr(values)
            buffers[i].float_count = values.size
            setattr(buffers[i], "pass", pass_id)
        _call("illum_render_passes", self.handle, ctypes.byref(options), float_ptr(rgba), rgba.size, buffers,
              len(passes))


def write_image(path, rgba, width, height, png_encoding=PNG_SRGB):
    """rgba: top-down float32 numpy array of width*height*4 values."""
    _call("illum_write_image", os.fsencode(path), float_ptr(rgba), width, height, png_encoding)


def pass_info(pass_id):
    """(name, channels, methods bit set) of an IllumPass (illum_get_pass_info)."""
    info = PassInfo()
    info.struct_size = ctypes.sizeof(PassInfo)
    _call("illum_get_pass_info", pass_id, ctypes.byref(info))
    return info.name.decode(), info.channels, info.methods


# ---- radiosity results --------------------------------------------------------


def radiosity_vertex_colors(scene, vertex_counts):
    """Solves radiosity for `scene` (illum_get_vertex_radiosity) and returns,
    per mesh (in add order), a float32 array of 3 * vertex_count values in
    the order of the mesh's positions."""
    import numpy as np

    out = []
    for index, count in enumerate(vertex_counts):
        rgb = np.empty(count * 3, dtype=np.float32)
        _call("illum_get_vertex_radiosity", scene.handle, index, float_ptr(rgb), rgb.size)
        out.append(rgb)
    return out
