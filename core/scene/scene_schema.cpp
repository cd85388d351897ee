// JSON Schema and Markdown tables from the descriptor tables (scene_schema.h).
#include "core/scene/scene_schema.h"

#include "core/scene/descriptors.h"

#include <stdexcept>

namespace dragonfire::core {
namespace {

using namespace scene_detail;

// JSON Schema ---------------------------------------------------------------------

Json range_schema(const Range& r, bool integer)
{
    Json s = {{"type", integer ? "integer" : "number"}};
    if (std::isfinite(r.lo)) s[r.lo_open ? "exclusiveMinimum" : "minimum"] = r.lo;
    if (std::isfinite(r.hi)) s[r.hi_open ? "exclusiveMaximum" : "maximum"] = r.hi;
    return s;
}

Json array_schema(Json items, std::size_t lo, std::size_t hi)
{
    return {{"type", "array"}, {"minItems", lo}, {"maxItems", hi}, {"items", std::move(items)}};
}

Json object_schema(const Table& table);

// The constant form of a value.
Json value_schema(const Field& f)
{
    switch (f.type) {
    case ValueType::integer: return range_schema(f.range, true);
    case ValueType::number: return range_schema(f.range, false);
    case ValueType::boolean: return {{"type", "boolean"}};
    case ValueType::string: return {{"type", "string"}};
    case ValueType::vec3: return array_schema(range_schema(f.vec3->component, false), 3, 3);
    case ValueType::number_array: return array_schema(range_schema(f.range, false), f.min_items, f.max_items);
    case ValueType::enumeration: {
        Json names = Json::array();
        for (std::string_view name : f.names) names.push_back(std::string(name));
        return {{"enum", std::move(names)}};
    }
    case ValueType::object: return object_schema(*f.nested);
    case ValueType::object_array: return array_schema(object_schema(*f.nested), f.min_items, f.max_items);
    }
    return Json::object();
}

// {"keyframes": [[t, value], ...]}, as Checker::keyframes reads it.
Json keyframes_schema(Json value)
{
    Json key = {{"type", "array"},
                {"minItems", 2},
                {"maxItems", 2},
                {"prefixItems", Json::array({range_schema(kKeyTime, false), std::move(value)})}};
    Json list = {{"type", "array"}, {"minItems", 1}, {"items", std::move(key)}};
    return {{"type", "object"},
            {"properties", {{"keyframes", std::move(list)}, {"comment", Json::object()}}},
            {"required", Json::array({"keyframes"})},
            {"additionalProperties", false}};
}

std::string description(const Field& f)
{
    std::string text(f.meaning);
    std::string detail;
    if (!f.unit.empty()) detail += std::string(f.unit);
    if (!f.symbol.empty()) detail += (detail.empty() ? "thesis: " : "; thesis: ") + std::string(f.symbol);
    if (!f.note.empty()) detail += (detail.empty() ? "" : "; ") + std::string(f.note);
    if (f.animatable) detail += detail.empty() ? "animatable" : "; animatable";
    return detail.empty() ? text : text + " (" + detail + ")";
}

Json field_schema(const Table& table, const Field& f)
{
    Json s = value_schema(f);
    if (f.animatable || f.nullable) {
        Json any = Json::array({s});
        if (f.animatable) any.push_back(keyframes_schema(s));
        if (f.nullable) any.push_back({{"type", "null"}});
        s = {{"anyOf", std::move(any)}};
    }
    s["description"] = description(f);
    if (f.type != ValueType::object && f.type != ValueType::object_array) {
        const std::optional<Json> value = f.write(table.prototype(), f);
        if (value) s["default"] = *value;
        else if (f.nullable) s["default"] = nullptr;
    }
    return s;
}

// An object of `table` whose keys are those for which `applies` holds.
template <class Applies>
Json plain_object_schema(const Table& table, Applies applies, const std::string& type)
{
    Json properties = Json::object();
    Json required = Json::array();
    for (const Field& f : table.fields) {
        if (!applies(f)) continue;
        Json s = field_schema(table, f);
        if (f.key == table.discriminator) s = {{"const", type}, {"description", s["description"]}};
        properties[std::string(f.key)] = std::move(s);
        if (f.required) required.push_back(std::string(f.key));
    }
    properties["comment"] = {{"description", "a note; ignored"}};
    Json s = {{"type", "object"}, {"properties", std::move(properties)}};
    if (!required.empty()) s["required"] = std::move(required);
    s["additionalProperties"] = false;
    return s;
}

Json object_schema(const Table& table)
{
    if (table.discriminator.empty()) {
        return plain_object_schema(table, [](const Field&) { return true; }, {});
    }
    // One branch per type, each with only the keys that apply to it.
    Json branches = Json::array();
    for (std::string_view type : table.field(table.discriminator)->names) {
        branches.push_back(plain_object_schema(
            table, [&](const Field& f) { return f.applies_to(type); }, std::string(type)));
    }
    return {{"type", "object"}, {"required", Json::array({std::string(table.discriminator)})},
            {"oneOf", std::move(branches)}};
}

// Markdown ------------------------------------------------------------------------

std::string doc_value(const Json& v)
{
    if (v.is_number()) return format_number(v.get<double>());
    if (v.is_array()) {
        std::string text = "[";
        for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + doc_value(v[i]);
        return text + "]";
    }
    return v.dump();
}

std::string interval(const Range& r)
{
    return (r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(r.hi) + (r.hi_open ? ")" : "]");
}

std::string doc_default(const Table& table, const Field& f)
{
    if (f.required) return "required";
    if (f.type == ValueType::object) return "";
    const std::optional<Json> value = f.write(table.prototype(), f);
    if (!value) return f.nullable ? "`null`" : "absent";
    if (value->is_array() || value->is_string()) return "`" + doc_value(*value) + "`";
    return doc_value(*value);
}

std::string doc_valid(const Field& f)
{
    std::string text;
    switch (f.type) {
    case ValueType::integer:
        text = "integer " + format_number(f.range.lo) + " … " + format_number(f.range.hi);
        break;
    case ValueType::number: text = interval(f.range); break;
    case ValueType::boolean: text = "bool"; break;
    case ValueType::string: text = "string"; break;
    case ValueType::vec3: text = std::string(f.vec3->doc); break;
    case ValueType::number_array:
        text = "array of " + std::to_string(f.min_items) + " … " + std::to_string(f.max_items) + " numbers in " +
               interval(f.range);
        break;
    case ValueType::object: text = "object"; break;
    case ValueType::object_array:
        text = "array of " + std::to_string(f.min_items) + " … " + std::to_string(f.max_items) + " objects";
        break;
    case ValueType::enumeration:
        for (std::size_t i = 0; i < f.names.size(); ++i) text += (i ? ", `\"" : "`\"") + std::string(f.names[i]) + "\"`";
        break;
    }
    if (!f.note.empty()) text += ", " + std::string(f.note);
    if (f.animatable) text += ", animatable";
    if (f.nullable) text += ", or `null`";
    return text;
}

std::string cell(std::string_view text) { return text.empty() ? "–" : std::string(text); }

const Table& find_table(std::string_view name)
{
    for (const Table* table : all_tables()) {
        if (table->name == name) return *table;
    }
    throw std::out_of_range("no scene table named \"" + std::string(name) + "\"");
}

}  // namespace

std::string scene_json_schema()
{
    Json schema = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                   {"title", "dragonfire scene"},
                   {"description", "A dragonfire scene file (docs/scene-format.md). Generated by `dragonfire schema` "
                                   "from the tables the reader uses."}};
    const Json body = object_schema(scene_table());
    for (auto it = body.begin(); it != body.end(); ++it) schema[it.key()] = *it;
    return schema.dump(2) + "\n";
}

std::vector<std::string> scene_table_names()
{
    std::vector<std::string> names;
    for (const Table* table : all_tables()) names.emplace_back(table->name);
    return names;
}

std::string scene_markdown_table(std::string_view name)
{
    const Table& table = find_table(name);
    const bool typed = !table.discriminator.empty();
    std::string text = typed ? "| Key | Types | Thesis | Unit | Default | Valid | Meaning |\n|---|---|---|---|---|---|---|\n"
                             : "| Key | Thesis | Unit | Default | Valid | Meaning |\n|---|---|---|---|---|---|\n";
    for (const Field& f : table.fields) {
        text += "| `" + std::string(f.key) + "` | ";
        if (typed) {
            std::string types = f.types.empty() ? std::string("all") : std::string(f.types);
            for (std::size_t at = types.find(' '); at != std::string::npos; at = types.find(' ', at + 2)) {
                types.replace(at, 1, ", ");
            }
            text += types + " | ";
        }
        text += cell(f.symbol) + " | " + cell(f.unit) + " | " + cell(doc_default(table, f)) + " | " + doc_valid(f) +
                " | " + std::string(f.meaning) + " |\n";
    }
    return text;
}

std::string regenerate_scene_tables(std::string_view doc)
{
    constexpr std::string_view kBegin = "<!-- BEGIN generated: ";
    constexpr std::string_view kEnd = "<!-- END generated -->";
    std::string out;
    std::string_view open;  // the section being replaced
    while (!doc.empty()) {
        const std::size_t cut = doc.find('\n');
        const std::string_view line = doc.substr(0, cut);
        doc.remove_prefix(cut == std::string_view::npos ? doc.size() : cut + 1);
        if (!open.empty()) {
            if (line != kEnd) continue;
            out += scene_markdown_table(open);
            open = {};
        } else if (line.starts_with(kBegin) && line.ends_with(" -->")) {
            open = line.substr(kBegin.size(), line.size() - kBegin.size() - 4);
            try {
                (void)find_table(open);
            } catch (const std::out_of_range& e) {
                throw std::invalid_argument(e.what());
            }
        }
        out += line;
        if (cut != std::string_view::npos) out += '\n';
    }
    if (!open.empty()) throw std::invalid_argument("generated section \"" + std::string(open) + "\" has no end line");
    return out;
}

}  // namespace dragonfire::core
