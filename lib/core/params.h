// The parameter registry and the dictionary that carries values to the objects that use them.
// One table (registry.cpp) is the single source of truth for names, types, defaults, ranges
// and docs: the C API validates against it, and the CLI, bindings and docs are generated from it.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include "core/math.h"

namespace lg {

enum class ParamType : int32_t { Int = 0, Float = 1, Float3 = 2, String = 3 };

const char* paramTypeName(ParamType type);

struct ParamSpec {
    const char* scope;      // the object that consumes it: "shading", "render", ...
    const char* name;       // unique within its scope; one type across scopes
    ParamType type;
    double minValue;        // inclusive bounds (per component for float3)
    double maxValue;
    bool minExclusive;      // true when the lower bound itself is not allowed (e.g. steps > 0)
    bool maxExclusive;      // likewise for the upper bound (e.g. anisotropy < 1)
    double defaults[3];     // numbers: int/float use [0]
    const char* defaultString;
    const char* doc;
};

// The whole registry, in a fixed order.
const std::vector<ParamSpec>& paramRegistry();
// The entry (scope, name), or nullptr.
const ParamSpec* findParam(const std::string& scope, const std::string& name);

// Closest registry name to `name` among `candidates` (empty if nothing is close).
std::string suggestName(const std::string& name, const std::vector<std::string>& candidates);

struct ParamValue {
    ParamType type = ParamType::Int;
    int64_t intValue = 0;
    double numbers[3] = {0, 0, 0};
    std::string text;
};

// A name -> value dictionary. Setting checks that the name exists in some scope and that the
// type fits; ranges and scope are checked by ParamReader when an object consumes it.
class ParamDict {
public:
    void setInt(const std::string& name, int64_t value);
    void setFloat(const std::string& name, double value);
    void setFloat3(const std::string& name, Vec3 value);
    void setString(const std::string& name, const std::string& value);
    void unset(const std::string& name) { values_.erase(name); }
    const std::map<std::string, ParamValue>& values() const { return values_; }

private:
    ParamType expectedType(const std::string& name) const;
    std::map<std::string, ParamValue> values_;
};

// Reads the parameters of one scope from a dictionary (which may be null: all defaults).
// Construction fails on any name that does not belong to the scope; each getter checks range.
class ParamReader {
public:
    ParamReader(const ParamDict* dict, const std::string& scope);
    // Fails unless every set name is one of `allowed` (e.g. the parameters of one light type).
    void restrictTo(const std::vector<std::string>& allowed, const std::string& what) const;

    bool isSet(const std::string& name) const;
    int64_t getInt(const std::string& name) const;
    double getFloat(const std::string& name) const;
    Vec3 getFloat3(const std::string& name) const;
    std::string getString(const std::string& name) const;
    // A string parameter that must be one of `choices`: fails with "parameter 'name' is 'x';
    // expected a, b or c" otherwise.
    std::string getChoice(const std::string& name, std::initializer_list<const char*> choices) const;

private:
    const ParamSpec& spec(const std::string& name, ParamType type) const;
    const ParamValue* value(const std::string& name) const;
    void checkRange(const ParamSpec& spec, double value) const;

    const ParamDict* dict_;
    std::string scope_;
};

}  // namespace lg
