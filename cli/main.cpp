// The dragonfire command: argument parsing and the top-level error handling.
// Every failure ends as one line on stderr and an exit status from
// cli/exit_status.h; no exception escapes main. Every argument is checked
// here, before a command runs, so a bad one never touches OUT.
#include "backends/registry.h"
#include "cli/commands.h"
#include "cli/diagnostics.h"
#include "cli/exit_status.h"
#include "cli/schema_command.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace {

using namespace dragonfire::cli;

const std::vector<std::string> kCommands = {"simulate", "render", "validate", "devices", "schema", "farm"};
const std::vector<std::string> kTopLevelOptions = {"--help", "--version"};
constexpr const char* kExpectedCommand = "expected simulate, render, validate, schema, devices or farm";

// An argument error: exit 2, one line ending with where help is.
struct ArgumentError {
    std::string message;
    std::string command;  // "" for the top level
};

int report(const ArgumentError& error)
{
    print_error(error.message + "; see 'dragonfire " + (error.command.empty() ? "" : error.command + " ") + "--help'");
    return exit_invalid_input;
}

// " (did you mean X?)", else " (EXPECTED)" (or nothing) for a name nothing matched.
std::string suggestion_for(std::string_view typed, const std::vector<std::string>& candidates,
                           const std::string& expected)
{
    const std::string nearest = nearest_name(typed, candidates);
    if (!nearest.empty()) return " (did you mean " + nearest + "?)";
    return expected.empty() ? std::string() : " (" + expected + ")";
}

// The simulate options as typed. Integers stay text until parse_decimal reads
// them: CLI11's own conversion takes 0024 as octal and 0x10 as hex.
struct SimulateArguments {
    SimulateOptions options;
    std::string frames, frame_range, seed, threads = "0", checkpoint_every;
    CLI::Option* checkpoint_every_option = nullptr;
    CLI::Option* frames_option = nullptr;
    CLI::Option* frame_range_option = nullptr;
    CLI::Option* seed_option = nullptr;
};

std::string threads_expectation()
{
    const std::string limit = std::to_string(dragonfire::core::max_threads());
    return "an integer from 0 to " + limit + "; 0 takes every hardware thread, " + limit +
           " is 4 x the hardware threads, at most 1024";
}

// The options simulate and render share: backend, seed, threads, what to write, what to print.
void add_frame_options(CLI::App* command, SimulateArguments& args)
{
    SimulateOptions& options = args.options;
    command->add_option("--backend", options.backend,
                         "serial, openmp, opencl, or auto: the fastest compiled-in backend that starts")
        ->capture_default_str()
        ->type_name("NAME");
    command->add_option("--device", options.device, "OpenCL device: index or name substring (opencl only)")
        ->type_name("I");
    args.seed_option =
        command->add_option("--seed", args.seed, "Random seed, decimal 0..4294967295 (overrides the scene's seed)")
            ->type_name("S");
    command->add_option("--threads", args.threads,
                         "CPU threads for openmp: 0 (all hardware threads) to " +
                             std::to_string(dragonfire::core::max_threads()) + " (4 x hardware threads, at most 1024)")
        ->capture_default_str()
        ->type_name("N");
    command->add_flag("--particles", options.particles, "Also write particles/particles.NNNN.ply");
    command->add_flag("--volumes", options.volumes,
                       "Also write volumes/fire.NNNN.vdb (OpenVDB grids; voxel size: the scene's volume.voxel_size)");
    command->add_flag("--no-render", options.no_render, "Write no images (stats and particles only)");
    CLI::Option* quiet = command->add_flag("-q,--quiet", options.quiet, "No progress line, summary or warnings");
    CLI::Option* verbose = command->add_flag(
        "-v,--verbose", options.verbose, "Per frame on stderr: backend, phase timings, host<->device bytes");
    quiet->excludes(verbose);
    command->add_flag("--relaxed-math", options.relaxed_math,
                       "OpenCL only: -cl-fast-relaxed-math; faster, but results no longer match serial");
}

void add_simulate(CLI::App& app, SimulateArguments& args)
{
    SimulateOptions& options = args.options;
    CLI::App* simulate = app.add_subcommand("simulate", "Simulate a scene; write frames, particles and stats to OUT");
    simulate->footer(exit_status_footer);
    simulate->add_option("scene", options.scene, "Scene file (JSON, see docs/scene-format.md)")
        ->required()
        ->type_name("SCENE.json");
    simulate->add_option("-o,--output", options.output, "Output folder; created, existing files in it are replaced")
        ->required()
        ->type_name("OUT");
    args.frames_option =
        simulate->add_option("--frames", args.frames, "Frames to simulate, decimal (overrides the scene's frames)")
            ->type_name("N");
    args.frame_range_option =
        simulate->add_option("--frame-range", args.frame_range,
                             "Frames to write: A-B[xSTEP] from 1, e.g. 10-40x2 (frames before A are simulated, not written)")
            ->type_name("A-B[xS]");
    args.frame_range_option->excludes(args.frames_option);
    args.checkpoint_every_option =
        simulate->add_option("--checkpoint-every", args.checkpoint_every,
                             "Write the simulation state to OUT/checkpoints/state.NNNN.dfstate after every K-th frame")
            ->type_name("K");
    simulate->add_flag("--resume", options.resume,
                       "Continue the run in OUT after its last complete frame (from the newest checkpoint before it)");
    simulate
        ->add_flag("--skeleton-only", options.skeleton_only,
                   "Write every frame's skeleton to OUT/skeleton/skeleton.NNNN.dfstate; no fire particles, images or PLY")
        ->excludes(args.frame_range_option);
    add_frame_options(simulate, args);
}

void add_render(CLI::App& app, SimulateArguments& args)
{
    SimulateOptions& options = args.options;
    CLI::App* render = app.add_subcommand(
        "render", "Make frames from a skeleton cache (simulate --skeleton-only), as a full run makes them");
    render->footer(exit_status_footer);
    render->add_option("scene", options.scene, "Scene file (JSON): the one the cache was made from")
        ->required()
        ->type_name("SCENE.json");
    render->add_option("-o,--output", options.output, "Output folder; created, existing files in it are replaced")
        ->required()
        ->type_name("OUT");
    render->add_option("--skeleton", options.skeleton, "The skeleton cache: the OUT of simulate --skeleton-only")
        ->required()
        ->type_name("DIR");
    args.frame_range_option =
        render->add_option("--frame-range", args.frame_range, "Frames to make: A-B[xSTEP] from 1 (default: all)")
            ->type_name("A-B[xS]");
    add_frame_options(render, args);
}

// Unknown names are a typo on the command line (exit 2); a known backend that
// is not compiled in or does not start is a runtime failure (exit 1, later).
void check_backend_name(const std::string& name)
{
    const std::vector<std::string> known = dragonfire::core::known_backends();
    if (std::find(known.begin(), known.end(), name) != known.end()) return;
    throw InvalidInput("--backend " + echo_argument(name) + ": unknown backend" +
                       suggestion_for(name, known, "expected auto, serial, openmp or opencl"));
}

// OUT may exist as a folder (files in it are replaced); anything else there is
// refused before any work starts.
void check_output_path(const std::filesystem::path& output)
{
    if (output.empty()) throw InvalidInput("-o: the output folder is empty (expected a folder to write into)");
    std::error_code error;
    const auto status = std::filesystem::status(output, error);
    if (std::filesystem::exists(status) && !std::filesystem::is_directory(status))
        throw InvalidInput("-o " + echo_argument(output.string(), 512) +
                           ": exists and is not a directory (expected a folder to write into)");
}

// Everything simulate takes from the command line, checked and converted.
SimulateOptions checked(SimulateArguments& args)
{
    SimulateOptions options = args.options;
    if (args.frames_option != nullptr && args.frames_option->count() > 0)
        options.frames = static_cast<int>(
            parse_decimal("--frames", args.frames, 1, std::numeric_limits<int>::max(), "an integer >= 1"));
    if (args.frame_range_option->count() > 0) {
        options.frame_range = parse_frame_range(args.frame_range);
        options.frames = options.frame_range->last;  // the scene runs to the range's end
    }
    if (args.seed_option->count() > 0)
        options.seed = static_cast<std::uint32_t>(parse_decimal(
            "--seed", args.seed, 0, std::numeric_limits<std::uint32_t>::max(), "an integer from 0 to 4294967295"));
    if (args.checkpoint_every_option != nullptr && args.checkpoint_every_option->count() > 0)
        options.checkpoint_every = static_cast<int>(
            parse_decimal("--checkpoint-every", args.checkpoint_every, 1, kMaxFrame, "a frame count from 1"));
    options.threads =
        static_cast<int>(parse_decimal("--threads", args.threads, 0, dragonfire::core::max_threads(), threads_expectation()));
    check_backend_name(options.backend);
    check_output_path(options.output);
    return options;
}

// "--partciles: unknown option (did you mean --particles?)" for the first
// argument CLI11 could not place.
std::string unexpected_argument(const CLI::App& command, const std::string& extra)
{
    if (extra.empty() || extra.front() != '-')
        return echo_argument(extra) + ": unexpected argument (" + command.get_name() + " takes " +
               (command.get_name() == "devices" || command.get_name() == "schema" ? "no arguments" : "one SCENE.json") +
               ")";
    std::vector<std::string> names;
    for (const CLI::Option* option : command.get_options()) {
        for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
        for (const std::string& name : option->get_snames()) names.push_back("-" + name);
    }
    names.push_back("--version");
    return echo_argument(extra) + ": unknown option for " + command.get_name() + suggestion_for(extra, names, "");
}

// "SCENE.json" for a positional, "--output OUT" for an option.
std::string usage_name(const CLI::Option& option)
{
    if (option.get_positional()) return option.get_type_name();
    return option.get_name() + " " + option.get_type_name();
}

// "--output OUT is required" for the first required argument missing.
std::string missing_argument(const CLI::App& command, const std::string& fallback)
{
    for (const CLI::Option* option : command.get_options())
        if (option->get_required() && option->count() == 0) return usage_name(*option) + " is required";
    return fallback;
}

// CLI11 says "--frames: 1 required N missing" of an option given no value.
std::string missing_value(const CLI::App& command, const std::string& fallback)
{
    if (!fallback.ends_with(" missing")) return fallback;
    const CLI::Option* option = command.get_option_no_throw(fallback.substr(0, fallback.find(':')));
    if (option == nullptr || option->get_positional()) return fallback;
    return option->get_name() + ": a value is required (expected " + usage_name(*option) + ")";
}

std::string parse_error_message(const CLI::ParseError& error, const CLI::App& app, const CLI::App* command)
{
    if (command == nullptr) return error.what();
    // A mistyped option is reported before what it made missing: in
    // `simulate --partciles`, the typo is the mistake to fix first.
    const std::vector<std::string> extras = app.remaining(true);
    const bool extras_error = dynamic_cast<const CLI::ExtrasError*>(&error) != nullptr;
    const bool typo = !extras.empty() && extras.front().starts_with('-');
    if (!extras.empty() && (extras_error || typo)) return unexpected_argument(*command, extras.front());
    if (dynamic_cast<const CLI::RequiredError*>(&error) != nullptr) return missing_argument(*command, error.what());
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&error) != nullptr) return missing_value(*command, error.what());
    return error.what();
}

// What CLI11 itself would misreport, checked before it parses: --version
// anywhere (CLI11 only takes it before the command, and then says "A
// subcommand is required" of anything else), and a missing or mistyped command.
std::optional<int> check_command(int argc, char** argv)
{
    for (int i = 1; i < argc && std::string_view(argv[i]) != "--"; ++i) {
        if (std::string_view(argv[i]) == "--version") {
            std::cout << "dragonfire " << DRAGONFIRE_VERSION << '\n';
            return exit_success;
        }
    }
    if (argc < 2) return report({"a command is required (" + std::string(kExpectedCommand) + ")", ""});
    const std::string first = argv[1];
    if (first == "-h" || first == "--help") return std::nullopt;
    if (std::find(kCommands.begin(), kCommands.end(), first) != kCommands.end()) return std::nullopt;
    if (first.front() == '-')
        return report({echo_argument(first) + ": unknown option before the command" +
                           suggestion_for(first, kTopLevelOptions, "expected a command first: simulate, render, validate, schema, devices or farm"),
                       ""});
    return report({echo_argument(first) + ": unknown command" + suggestion_for(first, kCommands, kExpectedCommand), ""});
}

int run(int argc, char** argv)
{
    if (const std::optional<int> status = check_command(argc, argv)) return *status;
    // The farm parses its own arguments (--help included): all of them go over.
    if (std::string_view(argv[1]) == "farm") return run_farm(std::vector<std::string>(argv + 2, argv + argc));

    CLI::App app{"dragonfire: flames animated by structural modeling (Lamorlette & Foster 2002)", "dragonfire"};
    app.set_version_flag("--version", std::string("dragonfire ") + DRAGONFIRE_VERSION);
    app.require_subcommand(1);
    app.footer(exit_status_footer);

    SimulateArguments simulate;
    add_simulate(app, simulate);
    SimulateArguments render;
    add_render(app, render);

    std::filesystem::path validate_scene;
    CLI::App* validate = app.add_subcommand("validate", "Check a scene file; list every problem");
    validate->footer(exit_status_footer);
    validate->add_option("scene", validate_scene, "Scene file (JSON)")->required()->type_name("SCENE.json");

    CLI::App* devices = app.add_subcommand("devices", "List compiled-in backends and OpenCL platforms/devices");
    devices->footer(exit_status_footer);
    // Listed in --help only; run() hands `farm` over before parsing.
    app.add_subcommand("farm", "Render a scene on a Dask cluster: python3 -m dragonfire.farm (docs/farm.md)");

    SchemaOptions schema_options;
    CLI::App* schema = app.add_subcommand("schema", "Print the JSON Schema (draft 2020-12) of scene files");
    schema->footer(exit_status_footer);
    schema->add_flag("--markdown", schema_options.markdown,
                     "Print the key tables of docs/scene-format.md instead, each between its markers");
    schema->add_option("--update-doc", schema_options.update_doc,
                       "Rewrite the generated key tables of this doc (docs/scene-format.md) in place")
        ->type_name("FILE");

    // Listed under every command's --help; check_command acts on it.
    for (CLI::App* command : {app.get_subcommand("simulate"), app.get_subcommand("render"), validate, devices, schema})
        command->add_flag("--version")->description("Print the version and exit");

    // check_command has made sure argv[1] is a command or asks for help.
    const bool is_command = std::find(kCommands.begin(), kCommands.end(), argv[1]) != kCommands.end();
    const std::string command = is_command ? argv[1] : "";
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
        if (error.get_exit_code() == 0) return app.exit(error);  // --help
        const CLI::App* parsed = is_command ? app.get_subcommand(command) : nullptr;
        return report({parse_error_message(error, app, parsed), command});
    }

    if (command == "validate") return run_validate(validate_scene);
    if (command == "devices") return run_devices();
    if (command == "schema") return run_schema(schema_options);
    SimulateOptions options;
    try {
        options = checked(command == "render" ? render : simulate);
    } catch (const InvalidInput& error) {
        return report({error.what(), command});
    }
    return command == "render" ? run_render(options) : run_simulate(options);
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
