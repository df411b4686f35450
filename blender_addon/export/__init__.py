# SPDX-License-Identifier: MIT
"""From Blender's evaluated depsgraph to an Illum scene, one module per kind
of datablock (mesh, material, light, camera, world) and scene.py putting them
together. Nothing here renders; the same export feeds F12, the viewport, the
scene-file exporter and the subprocess mode."""
