#pragma once
/// \file
/// \brief Registration functions of the `artimate` subcommands, one per file.
///
/// To add a subcommand: write apps/<name>_commands.cpp defining
/// `void register_<name>_commands(CLI::App& app, Context& context)`, declare it here, add
/// it to the list in apps/main.cpp and the file to apps/CMakeLists.txt.

#include "apps/cli.h"

namespace CLI {
class App;
}

namespace artimate::cli {

/// `artimate ema info|convert|plot` (apps/ema_commands.cpp).
void register_ema_commands(CLI::App& app, Context& context);

/// `artimate example DIR` (apps/example_commands.cpp).
void register_example_commands(CLI::App& app, Context& context);

/// `artimate compile [CONFIG]` (apps/compile_commands.cpp).
void register_compile_commands(CLI::App& app, Context& context);

/// `artimate audit BUNDLE_OR_CONFIG` (apps/audit_commands.cpp).
void register_audit_commands(CLI::App& app, Context& context);
/// `artimate physics`: the FEM reference of the tongue (pipeline/physics.h).
void register_physics_commands(CLI::App& app, Context& context);

/// `artimate mri-import` and `artimate mesh check|repair|remesh|convert|tetrahedralize|register`
/// (apps/mesh_commands.cpp).
void register_mesh_commands(CLI::App& app, Context& context);

/// `artimate render BUNDLE` and `artimate view BUNDLE` (apps/render_commands.cpp).
void register_render_commands(CLI::App& app, Context& context);

/// `artimate web BUNDLE -o DIR [--serve]` (apps/web_commands.cpp).
void register_web_commands(CLI::App& app, Context& context);

} // namespace artimate::cli
