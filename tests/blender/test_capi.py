# SPDX-License-Identifier: MIT
"""The add-on's ctypes mirror plugin/include/illum/illum.h exactly: every
function of the header is declared in capi.py with the header's argument and
result types (and nothing else is), every struct's fields have the offsets
and sizes a C compiler makes of the header, the library's illum_init_* report
the same sizes, and the add-on's version is the header's and the library's.
Statuses become IllumError with the library's message. Run by ctest inside
Blender."""
import ctypes
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import illum_blender_test as T  # noqa: E402

T.enable_addon()
capi = T.submodule("capi")
HEADER_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "plugin", "include"))
# illum/illum_config.h (the version) is generated into the build.
INCLUDE_FLAGS = ["-I", HEADER_DIR] + sum((["-I", d] for d in os.environ.get("ILLUM_GENERATED_INCLUDE", "").split(":") if d), [])

STRUCTS = {
    "IllumCameraDesc": capi.CameraDesc,
    "IllumWorldDesc": capi.WorldDesc,
    "IllumTextureDesc": capi.TextureDesc,
    "IllumUvTransform": capi.UvTransform,
    "IllumMaterialDesc": capi.MaterialDesc,
    "IllumLightDesc": capi.LightDesc,
    "IllumMeshDesc": capi.MeshDesc,
    "IllumRenderSettings": capi.RenderSettings,
    "IllumSceneInfo": capi.SceneInfo,
    "IllumRenderOptions": capi.RenderOptions,
    # passes
    "IllumPassInfo": capi.PassInfo,
    "IllumPassBuffer": capi.PassBuffer,
    # instances
    "IllumInstanceDesc": capi.InstanceDesc,
}
INITS = {
    capi.CameraDesc: "illum_init_camera_desc",
    capi.WorldDesc: "illum_init_world_desc",
    capi.MaterialDesc: "illum_init_material_desc",
    capi.LightDesc: "illum_init_light_desc",
    capi.MeshDesc: "illum_init_mesh_desc",
    capi.RenderSettings: "illum_init_render_settings",
    capi.RenderOptions: "illum_init_render_options",
    capi.SceneInfo: "illum_init_scene_info",
    capi.PassBuffer: "illum_init_pass_buffer",
    capi.InstanceDesc: "illum_init_instance_desc",
}


def c_compiler():
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        raise unittest.SkipTest("no C compiler to read the header with")
    return cc


def run_c(lines):
    """Compiles and runs a C99 program against illum.h; returns its stdout."""
    tmp = tempfile.mkdtemp(prefix="illum_header_")
    src, exe = os.path.join(tmp, "probe.c"), os.path.join(tmp, "probe")
    with open(src, "w") as f:
        f.write("\n".join(lines))
    try:
        subprocess.run([c_compiler(), "-std=c99"] + INCLUDE_FLAGS + [src, "-o", exe], check=True)
        return subprocess.run([exe], capture_output=True, text=True, check=True).stdout
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def header_prototypes():
    """{name: (result type, [parameter types])} of every function in illum.h,
    read from the preprocessed header (comments and macros gone)."""
    src = '#include "illum/illum.h"\n'
    text = subprocess.run([c_compiler(), "-std=c99", "-E", "-P"] + INCLUDE_FLAGS + ["-"],
                          input=src, capture_output=True, text=True, check=True).stdout
    out = {}
    exported = re.escape('__attribute__((visibility("default")))')
    for m in re.finditer(exported + r"\s+([^;(]*?)\b(illum_\w+)\s*\(([^)]*)\)\s*;", text):
        params = [p.strip() for p in m.group(3).split(",")]
        if params == ["void"]:
            params = []
        out[m.group(2)] = (m.group(1).strip(), params)
    return out


def ctype_of(c_type):
    """The ctypes type a C parameter or result type (with or without its
    parameter name) must be declared with."""
    t = re.sub(r"\bconst\b", "", c_type)
    t = re.sub(r"\b(?!(?:void|char|int|float|u?int\d+_t|size_t|Illum\w+)\b)[a-z_]\w*\s*(\[\d*\])?\s*$", r"\1", t)
    t = re.sub(r"\[\d*\]", "*", t).replace(" ", "")
    scalars = {"void": None, "int": ctypes.c_int, "IllumStatus": ctypes.c_int, "uint32_t": ctypes.c_uint32,
               "int32_t": ctypes.c_int32, "uint64_t": ctypes.c_uint64, "size_t": ctypes.c_size_t,
               "float": ctypes.c_float, "char*": ctypes.c_char_p, "IllumScene": ctypes.c_void_p}
    if t in scalars:
        return scalars[t]
    if t.endswith("*"):
        inner = t[:-1]
        if inner in STRUCTS:
            return ctypes.POINTER(STRUCTS[inner])
        return ctypes.POINTER(ctype_of(inner))
    raise AssertionError("no ctypes mapping for the C type %r" % c_type)


class Functions(unittest.TestCase):
    def test_every_header_function_is_declared_with_its_types(self):
        header = header_prototypes()
        ours = capi.declarations()
        self.assertGreater(len(header), 30)
        self.assertEqual(sorted(set(header) - set(ours)), [], "in illum.h but not in capi.py")
        self.assertEqual(sorted(set(ours) - set(header)), [], "in capi.py but not in illum.h")
        for name, (result, params) in header.items():
            restype, argtypes = ours[name]
            self.assertIs(restype, ctype_of(result), "%s: result %s" % (name, result))
            self.assertEqual(len(argtypes), len(params), "%s: parameters %s" % (name, params))
            for i, (ours_t, param) in enumerate(zip(argtypes, params)):
                self.assertIs(ours_t, ctype_of(param), "%s: parameter %d (%s)" % (name, i, param))

    def test_every_header_struct_is_mirrored(self):
        with open(os.path.join(HEADER_DIR, "illum", "illum.h"), encoding="utf-8") as f:
            names = set(re.findall(r"typedef struct (Illum\w+) \{", f.read()))
        self.assertEqual(names, set(STRUCTS))

    def test_one_version_in_header_library_and_add_on(self):
        out = run_c(['#include <stdio.h>', '#include "illum/illum.h"',
                     'int main(void) { printf("%d %d %d %s", ILLUM_VERSION_MAJOR, ILLUM_VERSION_MINOR, '
                     'ILLUM_VERSION_PATCH, ILLUM_VERSION_STRING); return 0; }']).split()
        header = tuple(int(x) for x in out[:3])
        self.assertEqual(out[3], "%d.%d.%d" % header)
        self.assertEqual(capi.version(), header, "libillum's illum_get_version")
        self.assertEqual(tuple(T.ADDON.bl_info["version"]), header, "the add-on's bl_info")
        manifest = os.path.join(os.path.dirname(T.ADDON.__file__), "blender_manifest.toml")
        with open(manifest, encoding="utf-8") as f:
            self.assertIn('\nversion = "%d.%d.%d"\n' % header, f.read(), manifest)


class StructLayout(unittest.TestCase):
    def test_offsets_and_sizes_match_the_header(self):
        lines = ["#include <stdio.h>", "#include <stddef.h>", "#include \"illum/illum.h\"", "int main(void) {"]
        expected = []
        for cname, cls in STRUCTS.items():
            lines.append('printf("%%zu\\n", sizeof(%s));' % cname)
            expected.append(("sizeof(%s)" % cname, ctypes.sizeof(cls)))
            for field, _type in cls._fields_:
                lines.append('printf("%%zu\\n", offsetof(%s, %s));' % (cname, field))
                expected.append(("offsetof(%s, %s)" % (cname, field), getattr(cls, field).offset))
        lines += ["return 0;", "}"]
        got = [int(x) for x in run_c(lines).split()]
        self.assertEqual(len(got), len(expected))
        for (what, ours), theirs in zip(expected, got):
            self.assertEqual(ours, theirs, what)

    def test_library_struct_sizes(self):
        lib = capi.library()
        for cls, init in INITS.items():
            storage = ctypes.create_string_buffer(ctypes.sizeof(cls) + 512)
            desc = cls.from_buffer(storage)
            getattr(lib, init)(ctypes.byref(desc))
            self.assertEqual(desc.struct_size, ctypes.sizeof(cls), init)

    def test_defaults_come_from_the_library(self):
        m = capi.material_desc()
        self.assertAlmostEqual(m.kd[0], 0.8, places=6)
        self.assertEqual(m.n, 1.0)
        c = capi.camera_desc()
        self.assertEqual((c.width, c.height), (640, 480))
        self.assertAlmostEqual(c.fov_y, 40.0)

    def test_status_becomes_an_error_with_the_message(self):
        with self.assertRaises(capi.IllumError) as ctx:
            capi.Scene.load("/nonexistent/scene.json")
        self.assertEqual(ctx.exception.status, capi.STATUS_IO_ERROR)
        self.assertIn("/nonexistent/scene.json", str(ctx.exception))

    def test_released_handle_is_rejected(self):
        scene = capi.Scene.new()
        handle = scene.handle
        scene.close()
        status = capi.library().illum_release_scene(handle)
        self.assertEqual(status, capi.STATUS_INVALID_HANDLE)


if __name__ == "__main__":
    T.run([Functions, StructLayout])
