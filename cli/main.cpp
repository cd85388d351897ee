// The dragonfire command: argument parsing and the top-level error handling.
// Every failure ends as one line on stderr and an exit status from
// cli/exit_status.h; no exception escapes main.
#include "cli/commands.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <exception>
#include <iostream>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace {

using namespace dragonfire::cli;

// An integer option in [low, high]; the message says what was expected, in
// the same form as scene problems.
CLI::Validator integer_in(long long low, long long high, const std::string& expected)
{
    return CLI::Validator(
        [=](std::string& text) -> std::string {
            long long value = 0;
            if (!CLI::detail::lexical_cast(text, value)) return text + " is not an integer (expected " + expected + ")";
            if (value < low || value > high) return text + " is out of range (expected " + expected + ")";
            return {};
        },
        "", "integer_in");
}

void add_simulate(CLI::App& app, SimulateOptions& options, int& frames, std::int64_t& seed,
                  CLI::Option*& frames_option, CLI::Option*& seed_option)
{
    CLI::App* simulate = app.add_subcommand("simulate", "Simulate a scene; write frames, particles and stats to OUT");
    simulate->footer(exit_status_footer);
    simulate->add_option("scene", options.scene, "Scene file (JSON, see docs/scene-format.md)")
        ->required()
        ->type_name("SCENE.json");
    simulate->add_option("-o,--output", options.output, "Output folder; created, existing files in it are replaced")
        ->required()
        ->type_name("OUT");
    frames_option = simulate->add_option("--frames", frames, "Frames to simulate (overrides the scene's frames)")
                        ->check(integer_in(1, std::numeric_limits<int>::max(), "an integer >= 1"))
                        ->type_name("N");
    simulate->add_option("--backend", options.backend,
                         "serial, openmp, opencl, or auto: the fastest compiled-in backend that starts")
        ->capture_default_str()
        ->type_name("NAME");
    simulate->add_option("--device", options.device, "OpenCL device: index or name substring (opencl only)")
        ->type_name("I");
    seed_option = simulate->add_option("--seed", seed, "Random seed, 0..4294967295 (overrides the scene's seed)")
                      ->check(integer_in(0, std::numeric_limits<std::uint32_t>::max(), "an integer from 0 to 4294967295"))
                      ->type_name("S");
    simulate->add_option("--threads", options.threads, "CPU threads for openmp, 0 = all hardware threads")
        ->check(integer_in(0, std::numeric_limits<int>::max(), "an integer >= 0, 0 for all hardware threads"))
        ->capture_default_str()
        ->type_name("N");
    simulate->add_flag("--particles", options.particles, "Also write particles/particles.NNNN.ply");
    simulate->add_flag("--no-render", options.no_render, "Write no images (stats and particles only)");
    CLI::Option* quiet = simulate->add_flag("-q,--quiet", options.quiet, "No progress line, summary or warnings");
    CLI::Option* verbose = simulate->add_flag(
        "-v,--verbose", options.verbose, "Per frame on stderr: backend, phase timings, host<->device bytes");
    quiet->excludes(verbose);
    simulate->add_flag("--relaxed-math", options.relaxed_math,
                       "OpenCL only: -cl-fast-relaxed-math; faster, but results no longer match serial");
}

int run(int argc, char** argv)
{
    CLI::App app{"dragonfire: flames animated by structural modeling (Lamorlette & Foster 2002)", "dragonfire"};
    app.set_version_flag("--version", std::string("dragonfire ") + DRAGONFIRE_VERSION);
    app.require_subcommand(1);
    app.footer(exit_status_footer);

    SimulateOptions simulate_options;
    int frames = 0;
    std::int64_t seed = 0;
    CLI::Option* frames_option = nullptr;
    CLI::Option* seed_option = nullptr;
    add_simulate(app, simulate_options, frames, seed, frames_option, seed_option);

    std::filesystem::path validate_scene;
    CLI::App* validate = app.add_subcommand("validate", "Check a scene file; list every problem");
    validate->footer(exit_status_footer);
    validate->add_option("scene", validate_scene, "Scene file (JSON)")->required()->type_name("SCENE.json");

    CLI::App* devices = app.add_subcommand("devices", "List compiled-in backends and OpenCL platforms/devices");
    devices->footer(exit_status_footer);

    // CLI11 would only say "A subcommand is required" for a mistyped command.
    if (argc >= 2 && argv[1][0] != '-') {
        const std::string command = argv[1];
        if (command != "simulate" && command != "validate" && command != "devices") {
            print_error("unknown command '" + command + "' (expected simulate, validate or devices)");
            std::cerr << "Run 'dragonfire --help' for usage.\n";
            return exit_invalid_input;
        }
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
        if (error.get_exit_code() == 0) return app.exit(error);  // --help, --version
        print_error(error.what());
        const std::vector<CLI::App*> commands = app.get_subcommands();
        std::cerr << "Run 'dragonfire " << (commands.empty() ? std::string() : commands.front()->get_name() + " ")
                  << "--help' for usage.\n";
        return exit_invalid_input;
    }

    if (app.got_subcommand("validate")) return run_validate(validate_scene);
    if (app.got_subcommand("devices")) return run_devices();
    if (frames_option->count() > 0) simulate_options.frames = frames;
    if (seed_option->count() > 0) simulate_options.seed = static_cast<std::uint32_t>(seed);
    return run_simulate(simulate_options);
}

}  // namespace

int main(int argc, char** argv)
{
    try {
        return run(argc, argv);
    } catch (const InvalidInput& error) {
        print_error(error.what());
        return exit_invalid_input;
    } catch (const std::bad_alloc&) {
        print_error("out of memory (try fewer fire.particles_per_segment or a smaller render)");
        return exit_runtime_failure;
    } catch (const std::exception& error) {
        print_error(error.what());
        return exit_runtime_failure;
    } catch (...) {
        print_error("unexpected failure");
        return exit_runtime_failure;
    }
}
