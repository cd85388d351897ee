// The scene format's descriptor tables: the reader's unknown keys, the JSON
// Schema of `dragonfire schema` (every shipped scene validates, bad scenes do
// not), the generated tables of docs/scene-format.md, validate_scene on scenes
// built in code, and the budget's layout constants.
#include "core/scene/descriptors.h"
#include "core/scene/param_reader.h"
#include "core/scene/rules.h"
#include "core/scene/scene_parse.h"
#include "core/scene/scene_schema.h"
#include "core/model/fire_particles.h"
#include "core/sim/backend.h"
#include "kernels/df_noise.h"
#include "kernels/df_types.h"
#include "json_schema_subset.h"
#include "text_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using json_schema_subset::Json;

// The budget counts what the simulation lays out (core/scene may not include these headers).
static_assert(scene_detail::kArcTableSamples == DF_TABLE_SIZE);
static_assert(scene_detail::kArcTableStride == DF_TABLE_STRIDE);
static_assert(scene_detail::kMaxTurbulenceLatticeNodes == DF_TURB_MAX_NODES);
static_assert(sizeof(PointArrays) ==
              (scene_detail::kPointFloatArrays + scene_detail::kPointIdArrays) * sizeof(float*) + sizeof(std::size_t));
static_assert(std::is_same_v<decltype(PointArrays::vz), const float*> &&
              std::is_same_v<decltype(PointArrays::point_id), const std::uint32_t*>);

const fs::path kSource = DRAGONFIRE_SOURCE_DIR;

std::vector<std::string> lines(const std::vector<SceneProblem>& problems)
{
    std::vector<std::string> out;
    for (const SceneProblem& p : problems) out.push_back(p.line());
    return out;
}

// ParamReader -------------------------------------------------------------------

TEST(SceneSchema, UnknownKeysAreTheKeysNotRead)
{
    SceneParseResult result;
    const scene_detail::OverflowedLiterals none;
    scene_detail::Checker checker(result, none);
    const Json object = Json::parse(R"({"alpha": 1, "beta": 2, "comment": "x", "gamma": 3})");
    const std::string_view keys[] = {"alpha", "gamma"};
    scene_detail::ParamReader reader(checker, object, "thing", keys);
    ASSERT_TRUE(reader.ok());
    EXPECT_NE(reader.find("alpha"), nullptr);
    EXPECT_EQ(reader.find("missing"), nullptr);
    checker.report("thing.alpha", "a problem found while reading");
    reader.finish();
    // The unknown key is listed where the object began, before what reading found.
    EXPECT_EQ(lines(result.problems),
              (std::vector<std::string>{"thing.beta: unknown key (expected one of alpha, missing)",
                                        "thing.gamma: unknown key (expected one of alpha, missing)",
                                        "thing.alpha: a problem found while reading"}));
}

TEST(SceneSchema, EveryRowHasMeaningAndDefaultsComeFromTheStruct)
{
    for (const scene_detail::Table* table : scene_detail::all_tables()) {
        for (const scene_detail::Field& f : table->fields) {
            EXPECT_FALSE(f.meaning.empty()) << table->name << "." << f.key;
        }
    }
    // The default scene written by the tables reads back as the default scene.
    Scene defaults;
    defaults.emitters.emplace_back();
    const SceneParseResult back = parse_scene_text(scene_detail::write_scene(defaults).dump());
    ASSERT_TRUE(back.scene) << (back.problems.empty() ? "" : back.problems.front().line());
    EXPECT_EQ(scene_detail::write_scene(*back.scene), scene_detail::write_scene(defaults));
    EXPECT_EQ(back.scene->dynamics.cooling.at(0), DynamicsSettings{}.cooling.at(0));
    EXPECT_EQ(back.scene->fire.profile, FireSettings{}.profile);
}

// JSON Schema -----------------------------------------------------------------------

Json printed_schema() { return Json::parse(scene_json_schema()); }

std::vector<fs::path> shipped_scenes()
{
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(kSource / "scenes")) {
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    return files;
}

// The ```json blocks of a doc that are whole scenes.
std::vector<Json> doc_scenes(const fs::path& doc)
{
    std::vector<Json> scenes;
    const std::string text = read_text(doc);
    for (std::size_t at = text.find("```json\n"); at != std::string::npos; at = text.find("```json\n", at)) {
        at += 8;
        const std::size_t end = text.find("```", at);
        const Json block = Json::parse(text.substr(at, end - at), nullptr, false);
        if (block.is_object() && block.contains("emitters")) scenes.push_back(block);
        at = end;
    }
    return scenes;
}

TEST(SceneSchema, IsDraft2020_12)
{
    const Json schema = printed_schema();
    EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(schema["additionalProperties"], false);
    EXPECT_EQ(schema["required"], Json::array({"emitters"}));
}

TEST(SceneSchema, EveryShippedSceneValidates)
{
    const Json schema = printed_schema();
    json_schema_subset::Validator validator;
    std::vector<fs::path> files = shipped_scenes();
    ASSERT_GE(files.size(), 5u);
    for (const fs::path& file : files) {
        const Json scene = Json::parse(read_text(file));
        const std::vector<std::string> errors = validator.validate(schema, scene);
        EXPECT_TRUE(errors.empty()) << file << ": " << errors.front();
        EXPECT_TRUE(parse_scene_file(file).scene) << file;
    }
    const std::vector<Json> documented = doc_scenes(kSource / "docs/scene-format.md");
    ASSERT_GE(documented.size(), 2u);  // the smallest scene and the example
    for (const Json& scene : documented) {
        const std::vector<std::string> errors = validator.validate(schema, scene);
        EXPECT_TRUE(errors.empty()) << scene.dump() << ": " << errors.front();
    }
}

// Each is refused by the reader and by the schema.
TEST(SceneSchema, BadScenesAreRejected)
{
    const Json schema = printed_schema();
    json_schema_subset::Validator validator;
    const char* bad[] = {
        R"({})",
        R"({"emitters": []})",
        R"({"emitters": [{"radius": -1}]})",
        R"({"emitters": [{"radiuss": 0.1}]})",
        R"({"emitters": [{}], "frames": 2.5})",
        R"({"emitters": [{}], "render": {"png": 0}})",
        R"({"emitters": [{"position": [0, 0]}]})",
        R"({"emitters": [{}], "wind": [{"type": "uniform", "axis": [0, 1, 0]}]})",
        R"({"emitters": [{}], "wind": [{"type": "vortx"}]})",
        R"({"emitters": [{}], "wind": [{"strength": 1}]})",
        R"({"emitters": [{}], "dynamics": {"cooling": {"keyframes": [[0, 1, 2]]}}})",
        R"({"emitters": [{}], "dynamics": {"cooling": {"keyframes": []}}})",
        R"({"emitters": [{}], "spline": {"growth": {"keyframes": [[0, 1]]}}})",
        R"({"emitters": [{}], "render": {"camera": {"fov": 180}}})",
        R"({"emitters": [{}], "fire": {"profile": [0.5]}})",
        R"({"emitters": [{}], "render": {"background": null}})",
    };
    for (const char* text : bad) {
        EXPECT_FALSE(validator.validate(schema, Json::parse(text)).empty()) << text;
        EXPECT_FALSE(parse_scene_text(text).scene) << text;
    }
    const char* good[] = {
        R"({"emitters": [{"velocity": null, "comment": 1}], "separation": {"frequency": null}})",
        R"({"emitters": [{}], "separation": {"frequency": {"keyframes": [[0, 2], [1, 3]], "comment": "x"}}})",
        R"({"emitters": [{}], "frames": 24.0, "wind": [{"type": "sink", "axis": [0, 0, 1], "core_radius": 0.1}]})",
    };
    for (const char* text : good) {
        const std::vector<std::string> errors = validator.validate(schema, Json::parse(text));
        EXPECT_TRUE(errors.empty()) << text << ": " << errors.front();
        EXPECT_TRUE(parse_scene_text(text).scene) << text;
    }
}

TEST(SceneSchema, CliPrintsTheSchema)
{
    std::FILE* pipe = ::popen((std::string(DRAGONFIRE_CLI) + " schema").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    EXPECT_EQ(::pclose(pipe), 0);
    EXPECT_EQ(out, scene_json_schema());
}

// docs/scene-format.md ------------------------------------------------------------------

TEST(SceneSchema, DocTablesAreGeneratedFromTheDescriptors)
{
    const fs::path doc = kSource / "docs/scene-format.md";
    const std::string text = read_text(doc);
    for (const std::string& name : scene_table_names()) {
        EXPECT_NE(text.find("<!-- BEGIN generated: " + name + " -->"), std::string::npos) << name;
    }
    const std::vector<std::string> now = lines_of(text), generated = lines_of(regenerate_scene_tables(text));
    for (std::size_t i = 0; i < std::max(now.size(), generated.size()); ++i) {
        const std::string a = i < now.size() ? now[i] : "(end of file)";
        const std::string b = i < generated.size() ? generated[i] : "(end of file)";
        ASSERT_EQ(a, b) << doc << " line " << i + 1
                        << " differs from the descriptors; run: dragonfire schema --update-doc docs/scene-format.md";
    }
}

TEST(SceneSchema, RegeneratingRefusesUnknownTables)
{
    EXPECT_THROW(regenerate_scene_tables("<!-- BEGIN generated: nothing -->\n<!-- END generated -->\n"),
                 std::invalid_argument);
    EXPECT_THROW(regenerate_scene_tables("<!-- BEGIN generated: fire -->\n"), std::invalid_argument);
    const std::string fresh = regenerate_scene_tables("a\n<!-- BEGIN generated: fire -->\nold\n<!-- END generated -->\nb\n");
    EXPECT_EQ(fresh, "a\n<!-- BEGIN generated: fire -->\n" + scene_markdown_table("fire") + "<!-- END generated -->\nb\n");
}

// validate_scene ----------------------------------------------------------------------

// A scene in code gives exactly the problems the same values give in a file.
void expect_same_problems(const Scene& scene, const std::string& file_text)
{
    const SceneParseResult file = parse_scene_text(file_text);
    ASSERT_FALSE(file.problems.empty()) << file_text;
    EXPECT_EQ(lines(validate_scene(scene)), lines(file.problems)) << file_text;
}

Scene one_emitter()
{
    Scene scene;
    scene.emitters.emplace_back();
    return scene;
}

TEST(SceneSchema, ValidSceneInCodeHasNoProblems)
{
    EXPECT_TRUE(validate_scene(one_emitter()).empty());
    Scene scene = one_emitter();
    scene.wind.push_back(WindSettings{WindType::vortex});
    scene.separation.frequency = AnimatedFloat(std::vector<std::pair<double, float>>{{0.0, 2.0f}, {1.0, 3.0f}});
    EXPECT_TRUE(validate_scene(scene).empty()) << lines(validate_scene(scene)).front();
}

TEST(SceneSchema, BadRadiusInCodeGivesTheFileMessage)
{
    Scene scene = one_emitter();
    scene.emitters[0].radius = -0.1f;
    expect_same_problems(scene, R"({"emitters": [{"radius": -0.1}]})");
    EXPECT_EQ(lines(validate_scene(scene)),
              std::vector<std::string>{"emitters[0].radius: -0.1 is out of range (expected a number > 0 and <= 100, metres)"});
}

TEST(SceneSchema, BadDirectionInCodeGivesTheFileMessage)
{
    Scene scene = one_emitter();
    scene.wind.push_back(WindSettings{});
    scene.wind[0].direction = glm::vec3(0.0f);
    expect_same_problems(scene, R"({"emitters": [{}], "wind": [{"type": "uniform", "direction": [0, 0, 0]}]})");
    scene.wind[0].direction = AnimatedVec3(std::vector<std::pair<double, glm::vec3>>{
        {0.0, glm::vec3(1, 0, 0)}, {1.0, glm::vec3(-1, 0, 0)}});
    expect_same_problems(scene, R"({"emitters": [{}], "wind": [{"type": "uniform", "direction":
        {"keyframes": [[0, [1, 0, 0]], [1, [-1, 0, 0]]]}}]})");
}

TEST(SceneSchema, BadKeyframesInCodeGiveTheFileMessage)
{
    Scene scene = one_emitter();
    scene.dynamics.cooling = AnimatedFloat(std::vector<std::pair<double, float>>{{1.0, 5.0f}, {0.5, -2.0f}});
    expect_same_problems(scene, R"({"emitters": [{}], "dynamics": {"cooling": {"keyframes": [[1, 5], [0.5, -2]]}}})");
    scene.dynamics.cooling = AnimatedFloat(std::vector<std::pair<double, float>>{});
    expect_same_problems(scene, R"({"emitters": [{}], "dynamics": {"cooling": {"keyframes": []}}})");
}

TEST(SceneSchema, CountsRulesAndBudgetInCodeGiveTheFileMessages)
{
    expect_same_problems(Scene{}, R"({"emitters": []})");
    Scene scene = one_emitter();
    scene.spline.control_points = 65;
    scene.render.width = 0;
    scene.render.camera.up = glm::vec3(0.0f, 0.0f, 0.0f);
    expect_same_problems(scene, R"({"emitters": [{}], "spline": {"control_points": 65},
        "render": {"width": 0, "camera": {"up": [0, 0, 0]}}})");
    scene = one_emitter();
    scene.dynamics.start_temperature = 200.0f;
    scene.separation.max_height = 0.3f;
    expect_same_problems(scene, R"({"emitters": [{}], "dynamics": {"start_temperature": 200},
        "separation": {"max_height": 0.3}})");
    scene = one_emitter();
    scene.emitters[0].splines = 1000;
    scene.fire.particles_per_segment = 10000000;
    expect_same_problems(scene, R"({"emitters": [{"splines": 1000}], "fire": {"particles_per_segment": 10000000}})");
}

TEST(SceneSchema, NonFiniteValuesInCodeAreRefused)
{
    Scene scene = one_emitter();
    scene.render.exposure = std::numeric_limits<float>::quiet_NaN();
    scene.emitters[0].position = glm::vec3(0.0f, std::numeric_limits<float>::infinity(), 0.0f);
    EXPECT_EQ(lines(validate_scene(scene)),
              (std::vector<std::string>{
                  "emitters[0].position[1]: inf is not a finite number (expected a number >= -1000000 and <= 1000000, "
                  "metres)",
                  "render.exposure: nan is not a finite number (expected a number >= 0 and <= 1000000)"}));
}

}  // namespace
}  // namespace dragonfire::core
