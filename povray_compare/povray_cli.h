#pragma once
// The `illum pov` and `illum compare` subcommands (the CLI's main registers
// them when ILLUM_HAVE_POVRAY_COMPARE is defined):
//   illum pov SCENE -o scene.pov [--method M] [--model M] [--shading S] [--strict]
//       writes scene.pov and scene.ini (render with `povray scene.ini`)
//   illum compare SCENE -o REPORT_DIR [...same flags] [--thresholds FILE] [--povray BIN]
//       renders with Illum and POV-Ray and writes REPORT_DIR/report.html and report.json
//   illum compare --suite SCENE_DIR -o OUT_DIR [...]
//       every *.json scene of SCENE_DIR into OUT_DIR/<stem>/, plus OUT_DIR/index.html;
//       thresholds default to SCENE_DIR/thresholds.json
// Errors are thrown (illum::Error, or CLI::RuntimeError with exit status 1
// when a comparison fails its thresholds) for main to report.
#include <CLI/CLI.hpp>

void add_povray_commands(CLI::App& app);
