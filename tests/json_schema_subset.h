// A small, strict validator of the subset of JSON Schema draft 2020-12 that
// `dragonfire schema` emits: type, minimum/maximum and their exclusive forms,
// enum, const, anyOf, oneOf, properties, required, additionalProperties,
// items, prefixItems, minItems, maxItems; title, description, default and
// $schema are annotations. A keyword outside the subset throws, so the schema
// cannot grow a rule this validator silently ignores.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace json_schema_subset {

using Json = nlohmann::ordered_json;

class Validator {
public:
    // Every violation, each as "instance/path: what".
    std::vector<std::string> validate(const Json& schema, const Json& instance)
    {
        errors_.clear();
        check(schema, instance, "");
        return errors_;
    }

private:
    std::vector<std::string> errors_;

    void fail(const std::string& path, const std::string& what) { errors_.push_back((path.empty() ? "/" : path) + ": " + what); }

    static bool has_type(const Json& v, const std::string& type)
    {
        if (type == "integer") {
            return v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                             v.get<double>() == std::floor(v.get<double>()));
        }
        if (type == "number") return v.is_number();
        if (type == "boolean") return v.is_boolean();
        if (type == "string") return v.is_string();
        if (type == "array") return v.is_array();
        if (type == "object") return v.is_object();
        if (type == "null") return v.is_null();
        throw std::invalid_argument("unsupported type \"" + type + "\"");
    }

    // True when `instance` is valid against `schema`; errors of the attempt are discarded.
    bool valid(const Json& schema, const Json& instance, const std::string& path)
    {
        const std::size_t before = errors_.size();
        check(schema, instance, path);
        const bool ok = errors_.size() == before;
        errors_.resize(before);
        return ok;
    }

    void check(const Json& schema, const Json& v, const std::string& path)
    {
        if (schema.is_boolean()) {
            if (!schema.get<bool>()) fail(path, "not allowed (schema false)");
            return;
        }
        if (!schema.is_object()) throw std::invalid_argument("a schema must be an object or a boolean at " + path);
        static const std::set<std::string> kKnown = {
            "$schema", "title", "description", "default", "type", "minimum", "maximum", "exclusiveMinimum",
            "exclusiveMaximum", "enum", "const", "anyOf", "oneOf", "properties", "required",
            "additionalProperties", "items", "prefixItems", "minItems", "maxItems"};
        for (auto it = schema.begin(); it != schema.end(); ++it) {
            if (!kKnown.count(it.key())) throw std::invalid_argument("unsupported keyword \"" + it.key() + "\"");
        }
        if (auto t = schema.find("type"); t != schema.end() && !has_type(v, t->get<std::string>())) {
            fail(path, v.dump() + " is not of type " + t->get<std::string>());
            return;
        }
        if (v.is_number()) check_number(schema, v.get<double>(), path);
        if (auto e = schema.find("enum"); e != schema.end()) {
            bool found = false;
            for (const Json& option : *e) found = found || option == v;
            if (!found) fail(path, v.dump() + " is not one of " + e->dump());
        }
        if (auto c = schema.find("const"); c != schema.end() && *c != v) fail(path, v.dump() + " is not " + c->dump());
        if (auto any = schema.find("anyOf"); any != schema.end()) {
            bool ok = false;
            for (const Json& branch : *any) ok = ok || valid(branch, v, path);
            if (!ok) fail(path, "matches none of anyOf");
        }
        if (auto one = schema.find("oneOf"); one != schema.end()) {
            int matches = 0;
            for (const Json& branch : *one) matches += valid(branch, v, path) ? 1 : 0;
            if (matches != 1) fail(path, "matches " + std::to_string(matches) + " of oneOf (expected exactly 1)");
        }
        if (v.is_object()) check_object(schema, v, path);
        if (v.is_array()) check_array(schema, v, path);
    }

    void check_number(const Json& schema, double x, const std::string& path)
    {
        auto bound = [&](const char* key, auto ok) {
            if (auto b = schema.find(key); b != schema.end() && !ok(x, b->get<double>())) {
                fail(path, std::to_string(x) + " violates " + key + " " + b->dump());
            }
        };
        bound("minimum", [](double a, double b) { return a >= b; });
        bound("maximum", [](double a, double b) { return a <= b; });
        bound("exclusiveMinimum", [](double a, double b) { return a > b; });
        bound("exclusiveMaximum", [](double a, double b) { return a < b; });
    }

    void check_object(const Json& schema, const Json& v, const std::string& path)
    {
        const auto properties = schema.find("properties");
        if (auto required = schema.find("required"); required != schema.end()) {
            for (const Json& key : *required) {
                if (!v.contains(key.get<std::string>())) fail(path, "missing required \"" + key.get<std::string>() + "\"");
            }
        }
        const auto additional = schema.find("additionalProperties");
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string child = path + "/" + it.key();
            if (properties != schema.end() && properties->contains(it.key())) {
                check((*properties)[it.key()], *it, child);
            } else if (additional != schema.end()) {
                check(*additional, *it, child);
            }
        }
    }

    void check_array(const Json& schema, const Json& v, const std::string& path)
    {
        if (auto lo = schema.find("minItems"); lo != schema.end() && v.size() < lo->get<std::size_t>()) {
            fail(path, "has " + std::to_string(v.size()) + " items, fewer than " + lo->dump());
        }
        if (auto hi = schema.find("maxItems"); hi != schema.end() && v.size() > hi->get<std::size_t>()) {
            fail(path, "has " + std::to_string(v.size()) + " items, more than " + hi->dump());
        }
        std::size_t first = 0;
        if (auto prefix = schema.find("prefixItems"); prefix != schema.end()) {
            for (; first < prefix->size() && first < v.size(); ++first) {
                check((*prefix)[first], v[first], path + "/" + std::to_string(first));
            }
        }
        if (auto items = schema.find("items"); items != schema.end()) {
            for (std::size_t i = first; i < v.size(); ++i) check(*items, v[i], path + "/" + std::to_string(i));
        }
    }
};

}  // namespace json_schema_subset
