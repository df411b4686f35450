// `illum`: the command-line front end. Subcommands live in their own files;
// this is the one place where the CLI turns errors into messages and exit
// codes (cli_common.h lists them; --help prints them).
#include <cstdio>
#include <new>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "info_command.h"
#include "merge_command.h"
#include "render_command.h"
#include "core/util/error.h"

// The `pov` and `compare` subcommands, when povray_compare is built.
#if defined(ILLUM_HAVE_POVRAY_COMPARE) && __has_include("povray_compare/povray_cli.h")
#include "povray_compare/povray_cli.h"
#define ILLUM_ADD_POVRAY_COMMANDS 1
#endif

#ifndef ILLUM_VERSION_STRING
#define ILLUM_VERSION_STRING "unknown"
#endif

int main(int argc, char** argv) {
  using namespace illum;
  using namespace illum::cli;
  install_interrupt_handler();

  CLI::App app{"Illum: classic illumination models (Phong, OpenGL), flat/Gouraud/Phong shading,\n"
               "Whitted ray tracing and radiosity.",
               "illum"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "illum " ILLUM_VERSION_STRING);
  app.footer(exit_code_help());
  add_render_command(app);
  add_info_command(app);
  add_merge_command(app);
#ifdef ILLUM_ADD_POVRAY_COMMANDS
  add_povray_commands(app);
#endif

  // CLI11 only says "A subcommand is required" for an unknown word: name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known += (known.empty() ? "" : ", ") + sub->get_name();
      found = found || sub->get_name() == argv[1];
    }
    if (!found) {
      print_error(std::string("unknown command \"") + argv[1] + "\" (the commands are " + known + ")");
      return exit_code(Status::invalid_argument);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0: CLI11 prints them.
    if (e.get_exit_code() == 0) return app.exit(e);
    print_error(e.what());
    return exit_code(Status::invalid_argument);
  } catch (const CLI::Error& e) {
    // A subcommand's own failure with its own status (`compare` beyond its
    // thresholds exits 1).
    print_error(e.what());
    return e.get_exit_code() != 0 ? e.get_exit_code() : exit_code(Status::internal);
  } catch (const Error& e) {
    print_error(e.what());
    return exit_code(e.status());
  } catch (const std::bad_alloc&) {
    print_error("out of memory: an allocation failed (lower the resolution or samples, or see --memory-limit)");
    return exit_code(Status::out_of_memory);
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
    return exit_code(Status::internal);
  }
  return 0;
}
