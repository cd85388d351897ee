// The scene format as data: one descriptor table per JSON object, one row per
// key (type, unit, default, range, thesis symbol, meaning). The same rows
// read files, write scenes built in code back to JSON (so that they are held
// to the same rules), generate the tables of docs/scene-format.md and the
// JSON Schema of `dragonfire schema`. Internal to core/scene.
#pragma once

#include "core/model/scene.h"
#include "core/scene/param_reader.h"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dragonfire::core::scene_detail {

enum class ValueType { integer, number, boolean, string, vec3, number_array, object, object_array, enumeration };

struct Table;

struct Field {
    std::string_view key;
    ValueType type = ValueType::number;
    // For docs and the schema.
    std::string_view symbol;   // thesis symbol and where it is defined, "" when none
    std::string_view unit;     // short unit, "" when none
    std::string_view meaning;  // one line
    std::string_view note;     // a further rule for the "Valid" column (cross-field rules)
    // For reading (and so for the docs and the schema too).
    Range range{};                      // numbers, integers, elements of number arrays
    const Vec3Rule* vec3 = nullptr;     // vec3 values
    bool animatable = false;            // a constant or {"keyframes": [[t, v], ...]}
    bool nullable = false;              // null or absent: automatic
    bool required = false;
    std::size_t min_items = 0, max_items = 0;  // arrays
    std::string_view form;                     // arrays: what one element is; strings, enums: what is expected
    std::span<const std::string_view> names;   // enumerations
    std::string_view types;  // keys of a discriminated object: the types it applies to, space-separated; "" = all
    const Table* nested = nullptr;  // objects and arrays of objects
    // Reads the value at `path` into the member of `object` (a struct of the table's type).
    void (*read)(Checker& c, const Json& value, const std::string& path, void* object, const Field& self) = nullptr;
    // The member of `object` as a file writes it; nullopt: the key is absent.
    std::optional<Json> (*write)(const void* object, const Field& self) = nullptr;

    // Chainable setters for the tables.
    Field about(std::string_view symbol_, std::string_view unit_, std::string_view meaning_) const
    {
        Field f = *this;
        f.symbol = symbol_;
        f.unit = unit_;
        f.meaning = meaning_;
        return f;
    }
    Field with_note(std::string_view note_) const
    {
        Field f = *this;
        f.note = note_;
        return f;
    }
    Field for_types(std::string_view types_) const
    {
        Field f = *this;
        f.types = types_;
        return f;
    }
    Field is_required() const
    {
        Field f = *this;
        f.required = true;
        return f;
    }
    bool applies_to(std::string_view type) const;
};

struct Table {
    std::string_view name;  // as docs name it: "dynamics", "emitters[i]", "render.camera"
    std::span<const Field> fields;
    const void* (*prototype)();  // a default-constructed struct: the defaults
    std::string_view discriminator;  // the enumeration key that selects which keys apply; "" = none
    std::vector<std::string_view> keys;

    Table(std::string_view name_, std::span<const Field> fields_, const void* (*prototype_)(),
          std::string_view discriminator_ = {});
    const Field* field(std::string_view key) const;
};

// The tables, top level first, each nested one after the row that holds it.
const Table& scene_table();
std::vector<const Table*> all_tables();

// Reads a whole scene; the problems go to `c`.
Scene read_scene(Checker& c, const Json& root);
// `scene` as a file would hold it: read back, it gives the same scene.
Json write_scene(const Scene& scene);

// Reads `v` as an object of `table` into `object`.
void read_object(Checker& c, const Json& v, const std::string& path, const Table& table, void* object);
Json write_object(const Table& table, const void* object);

}  // namespace dragonfire::core::scene_detail
