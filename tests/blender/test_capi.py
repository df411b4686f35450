# SPDX-License-Identifier: MIT
"""The add-on's ctypes structs mirror plugin/include/illum/illum.h exactly:
every field's offset and every struct's size equal what a C compiler makes of
the header, and the library's illum_init_* report the same sizes. Statuses
become IllumError with the library's message. Run by ctest inside Blender."""
import ctypes
import os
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

STRUCTS = {
    "IllumCameraDesc": capi.CameraDesc,
    "IllumWorldDesc": capi.WorldDesc,
    "IllumMaterialDesc": capi.MaterialDesc,
    "IllumLightDesc": capi.LightDesc,
    "IllumMeshDesc": capi.MeshDesc,
    "IllumRenderSettings": capi.RenderSettings,
    "IllumSceneInfo": capi.SceneInfo,
    "IllumRenderOptions": capi.RenderOptions,
}
INITS = {
    capi.CameraDesc: "illum_init_camera_desc",
    capi.WorldDesc: "illum_init_world_desc",
    capi.MaterialDesc: "illum_init_material_desc",
    capi.LightDesc: "illum_init_light_desc",
    capi.MeshDesc: "illum_init_mesh_desc",
    capi.RenderSettings: "illum_init_render_settings",
    capi.RenderOptions: "illum_init_render_options",
}


class StructLayout(unittest.TestCase):
    def test_offsets_and_sizes_match_the_header(self):
        cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
        if cc is None:
            self.skipTest("no C compiler to read the header with")
        lines = ["#include <stdio.h>", "#include <stddef.h>", "#include \"illum/illum.h\"", "int main(void) {"]
        expected = []
        for cname, cls in STRUCTS.items():
            lines.append('printf("%%zu\\n", sizeof(%s));' % cname)
            expected.append(("sizeof(%s)" % cname, ctypes.sizeof(cls)))
            for field, _type in cls._fields_:
                lines.append('printf("%%zu\\n", offsetof(%s, %s));' % (cname, field))
                expected.append(("offsetof(%s, %s)" % (cname, field), getattr(cls, field).offset))
        lines += ["return 0;", "}"]
        tmp = tempfile.mkdtemp(prefix="illum_layout_")
        src, exe = os.path.join(tmp, "layout.c"), os.path.join(tmp, "layout")
        with open(src, "w") as f:
            f.write("\n".join(lines))
        subprocess.run([cc, "-std=c99", "-I", HEADER_DIR, src, "-o", exe], check=True)
        got = [int(x) for x in subprocess.run([exe], capture_output=True, text=True, check=True).stdout.split()]
        shutil.rmtree(tmp, ignore_errors=True)
        self.assertEqual(len(got), len(expected))
        for (what, ours), theirs in zip(expected, got):
            self.assertEqual(ours, theirs, what)

    def test_library_struct_sizes(self):
        lib = capi.library()
        inits = dict(INITS)
        if hasattr(lib, "illum_init_scene_info"):
            inits[capi.SceneInfo] = "illum_init_scene_info"
        for cls, init in inits.items():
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
    T.run([StructLayout])
