#include "core/params.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace lg {

const char* paramTypeName(ParamType type) {
    switch (type) {
        case ParamType::Int: return "int";
        case ParamType::Float: return "float";
        case ParamType::Float3: return "float3";
        case ParamType::String: return "string";
    }
    return "unknown";
}

const ParamSpec* findParam(const std::string& scope, const std::string& name) {
    for (const ParamSpec& spec : paramRegistry())
        if (scope == spec.scope && name == spec.name) return &spec;
    return nullptr;
}

namespace {

size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::vector<std::string> allNames() {
    std::vector<std::string> names;
    for (const ParamSpec& spec : paramRegistry()) names.push_back(spec.name);
    return names;
}

std::vector<std::string> scopeNames(const std::string& scope) {
    std::vector<std::string> names;
    for (const ParamSpec& spec : paramRegistry())
        if (scope == spec.scope) names.push_back(spec.name);
    return names;
}

std::string didYouMean(const std::string& name, const std::vector<std::string>& candidates) {
    const std::string best = suggestName(name, candidates);
    return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

// "an int", "a float", ...
std::string withArticle(ParamType type) {
    return std::string(type == ParamType::Int ? "an " : "a ") + paramTypeName(type);
}

std::string formatNumber(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
}

}  // namespace

std::string suggestName(const std::string& name, const std::vector<std::string>& candidates) {
    std::string best;
    size_t bestDistance = std::max<size_t>(2, name.size() / 3) + 1;
    for (const std::string& candidate : candidates) {
        const size_t d = editDistance(name, candidate);
        if (d < bestDistance) {
            bestDistance = d;
            best = candidate;
        }
    }
    return best;
}

ParamType ParamDict::expectedType(const std::string& name) const {
    for (const ParamSpec& spec : paramRegistry())
        if (name == spec.name) return spec.type;
    fail(Status::InvalidArgument,
         "unknown parameter '" + name + "'" + didYouMean(name, allNames()));
}

void ParamDict::setInt(const std::string& name, int64_t value) {
    const ParamType type = expectedType(name);
    if (type == ParamType::Float) {  // ints are accepted for floats: the promotion is exact enough
        setFloat(name, double(value));
        return;
    }
    if (type != ParamType::Int)
        fail(Status::InvalidArgument, "parameter '" + name + "' is " + withArticle(type) +
                                          ", not an int");
    ParamValue v;
    v.type = ParamType::Int;
    v.intValue = value;
    values_[name] = v;
}

void ParamDict::setFloat(const std::string& name, double value) {
    const ParamType type = expectedType(name);
    if (type != ParamType::Float)
        fail(Status::InvalidArgument, "parameter '" + name + "' is " + withArticle(type) +
                                          ", not a float");
    if (!std::isfinite(value))
        fail(Status::InvalidArgument, "parameter '" + name + "' must be finite, got " +
                                          formatNumber(value));
    ParamValue v;
    v.type = ParamType::Float;
    v.numbers[0] = value;
    values_[name] = v;
}

void ParamDict::setFloat3(const std::string& name, Vec3 value) {
    const ParamType type = expectedType(name);
    if (type != ParamType::Float3)
        fail(Status::InvalidArgument, "parameter '" + name + "' is " + withArticle(type) +
                                          ", not a float3");
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(value[i]))
            fail(Status::InvalidArgument, "parameter '" + name + "' must be finite, got " +
                                              formatNumber(value[i]) + " in component " +
                                              std::to_string(i));
    ParamValue v;
    v.type = ParamType::Float3;
    for (int i = 0; i < 3; ++i) v.numbers[i] = value[i];
    values_[name] = v;
}

void ParamDict::setString(const std::string& name, const std::string& value) {
    const ParamType type = expectedType(name);
    if (type != ParamType::String)
        fail(Status::InvalidArgument, "parameter '" + name + "' is " + withArticle(type) +
                                          ", not a string");
    ParamValue v;
    v.type = ParamType::String;
    v.text = value;
    values_[name] = v;
}

ParamReader::ParamReader(const ParamDict* dict, const std::string& scope)
    : dict_(dict), scope_(scope) {
    if (!dict_) return;
    for (const auto& entry : dict_->values()) {
        if (findParam(scope_, entry.first)) continue;
        std::string owners;
        for (const ParamSpec& spec : paramRegistry())
            if (entry.first == spec.name) owners += std::string(owners.empty() ? "" : ", ") + spec.scope;
        fail(Status::InvalidArgument,
             "parameter '" + entry.first + "' does not apply to " + scope_ +
                 (owners.empty() ? "" : " (it is a " + owners + " parameter)") +
                 didYouMean(entry.first, scopeNames(scope_)));
    }
}

void ParamReader::restrictTo(const std::vector<std::string>& allowed, const std::string& what) const {
    if (!dict_) return;
    for (const auto& entry : dict_->values()) {
        if (std::find(allowed.begin(), allowed.end(), entry.first) != allowed.end()) continue;
        std::string list;
        for (const std::string& name : allowed) list += (list.empty() ? "" : ", ") + name;
        fail(Status::InvalidArgument, "parameter '" + entry.first + "' does not apply to " +
                                          what + " (it takes " + list + ")");
    }
}

const ParamValue* ParamReader::value(const std::string& name) const {
    if (!dict_) return nullptr;
    const auto it = dict_->values().find(name);
    return it == dict_->values().end() ? nullptr : &it->second;
}

bool ParamReader::isSet(const std::string& name) const { return value(name) != nullptr; }

const ParamSpec& ParamReader::spec(const std::string& name, ParamType type) const {
    const ParamSpec* spec = findParam(scope_, name);
    if (!spec || spec->type != type)  // a programming error in the library, not user input
        fail(Status::Internal, "no " + std::string(paramTypeName(type)) + " parameter " + scope_ +
                                   "." + name + " in the registry");
    return *spec;
}

void ParamReader::checkRange(const ParamSpec& spec, double v) const {
    const bool belowMin = spec.minExclusive ? !(v > spec.minValue) : !(v >= spec.minValue);
    const bool aboveMax = spec.maxExclusive ? !(v < spec.maxValue) : !(v <= spec.maxValue);
    if (belowMin || aboveMax) {
        fail(Status::InvalidArgument,
             "parameter '" + std::string(spec.name) + "' (" + scope_ + ") is " + formatNumber(v) +
                 ", outside its valid range " + (spec.minExclusive ? "(" : "[") +
                 formatNumber(spec.minValue) + ", " + formatNumber(spec.maxValue) + (spec.maxExclusive ? ")" : "]"));
    }
}

int64_t ParamReader::getInt(const std::string& name) const {
    const ParamSpec& s = spec(name, ParamType::Int);
    const ParamValue* v = value(name);
    const int64_t result = v ? v->intValue : int64_t(s.defaults[0]);
    checkRange(s, double(result));
    return result;
}

double ParamReader::getFloat(const std::string& name) const {
    const ParamSpec& s = spec(name, ParamType::Float);
    const ParamValue* v = value(name);
    const double result = v ? v->numbers[0] : s.defaults[0];
    checkRange(s, result);
    return result;
}

Vec3 ParamReader::getFloat3(const std::string& name) const {
    const ParamSpec& s = spec(name, ParamType::Float3);
    const ParamValue* v = value(name);
    const double* n = v ? v->numbers : s.defaults;
    for (int i = 0; i < 3; ++i) checkRange(s, n[i]);
    return {n[0], n[1], n[2]};
}

std::string ParamReader::getString(const std::string& name) const {
    const ParamSpec& s = spec(name, ParamType::String);
    const ParamValue* v = value(name);
    return v ? v->text : std::string(s.defaultString);
}

std::string ParamReader::getChoice(const std::string& name, std::initializer_list<const char*> choices) const {
    const std::string text = getString(name);
    std::string expected;
    size_t i = 0;
    for (const char* choice : choices) {
        if (text == choice) return text;
        expected += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + std::string(choice);
        ++i;
    }
    fail(Status::InvalidArgument, "parameter '" + name + "' is '" + text + "'; expected " + expected);
}

}  // namespace lg
