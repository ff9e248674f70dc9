// Entry points for version, status and errors, contexts, parameters and the registry.
#include <cmath>

#include "api/handles.h"

using lg::api::guard;
using lg::api::require;

namespace lg::api {

namespace {
thread_local std::string lastError;
}

void setLastError(const std::string& message) { lastError = message; }
void clearLastError() { lastError.clear(); }
const lg::ParamDict* dictOf(const lg_params* params) { return params ? &params->dict : nullptr; }

}  // namespace lg::api

extern "C" {

uint32_t lg_version(void) { return LG_VERSION_NUMBER; }

const char* lg_version_string(void) {
#define LG_STR2(x) #x
#define LG_STR(x) LG_STR2(x)
    return LG_STR(LG_VERSION_MAJOR) "." LG_STR(LG_VERSION_MINOR) "." LG_STR(LG_VERSION_PATCH);
}

const char* lg_status_string(lg_status status) {
    switch (status) {
        case LG_OK: return "LG_OK";
        case LG_ERROR_INVALID_ARGUMENT: return "LG_ERROR_INVALID_ARGUMENT";
        case LG_ERROR_OUT_OF_MEMORY: return "LG_ERROR_OUT_OF_MEMORY";
        case LG_ERROR_IO: return "LG_ERROR_IO";
        case LG_ERROR_FORMAT: return "LG_ERROR_FORMAT";
        case LG_ERROR_NOT_FOUND: return "LG_ERROR_NOT_FOUND";
        case LG_ERROR_UNSUPPORTED: return "LG_ERROR_UNSUPPORTED";
        case LG_ERROR_CANCELLED: return "LG_ERROR_CANCELLED";
        case LG_ERROR_INTERNAL: return "LG_ERROR_INTERNAL";
        default: return "LG_ERROR_UNKNOWN";
    }
}

const char* lg_last_error(void) { return lg::api::lastError.c_str(); }

lg_status lg_context_create(lg_context** out) {
    return guard(__func__, [&] {
        require(out, "out");
        *out = new lg_context();
    });
}

lg_status lg_context_retain(lg_context* context) { return lg::api::retain(__func__, context); }
lg_status lg_context_release(lg_context* context) { return lg::api::release(__func__, context); }

lg_status lg_context_set_threads(lg_context* context, int32_t threads) {
    return guard(__func__, [&] {
        require(context, "context");
        if (threads < 0 || threads > 4096)
            lg::fail(lg::Status::InvalidArgument, "threads is " + std::to_string(threads) +
                                                      "; expected 0 (all) to 4096");
        context->context.setThreads(threads);
    });
}

lg_status lg_context_set_log_callback(lg_context* context, lg_log_fn fn, void* user, int32_t min_level) {
    return guard(__func__, [&] {
        require(context, "context");
        if (min_level < LG_LOG_DEBUG || min_level > LG_LOG_ERROR)
            lg::fail(lg::Status::InvalidArgument, "min_level is " + std::to_string(min_level) +
                                                      "; expected LG_LOG_DEBUG..LG_LOG_ERROR");
        if (!fn) {
            context->context.setLog(nullptr, lg::LogLevel::Error);
            return;
        }
        context->context.setLog([fn, user](lg::LogLevel level, const char* message) {
            fn(user, int32_t(level), message);
        }, lg::LogLevel(min_level));
    });
}

lg_status lg_context_set_progress_callback(lg_context* context, lg_progress_fn fn, void* user) {
    return guard(__func__, [&] {
        require(context, "context");
        if (!fn) {
            context->context.setProgress(nullptr);
            return;
        }
        context->context.setProgress([fn, user](const char* stage, double fraction) {
            return fn(user, stage, fraction) == 0;
        });
    });
}

lg_status lg_context_set_memory_limit(lg_context* context, uint64_t bytes) {
    return guard(__func__, [&] {
        require(context, "context");
        context->context.setMemoryLimit(bytes);
    });
}

lg_status lg_context_set_color_config(lg_context* context, const char* path) {
    return guard(__func__, [&] {
        require(context, "context");
        auto config = lg::ColorConfig::load(path ? path : "");
        context->context.log(lg::LogLevel::Info, "colour config " + config->source() + ": working space '" +
                                                     config->workingSpace() + "'");
        context->setColor(std::move(config));
    });
}

lg_status lg_context_color_config(lg_context* context, const char** source, const char** working_space) {
    return guard(__func__, [&] {
        require(context, "context");
        const auto config = context->color();
        if (source) *source = config->source().c_str();
        if (working_space) *working_space = config->workingSpace().c_str();
    });
}

namespace {
const std::vector<std::string>& colorNames(lg_context* context, int32_t kind, const char* display) {
    require(context, "context");
    using Names = lg::ColorConfig::Names;
    Names which;
    switch (kind) {
    case LG_COLOR_SPACES: which = Names::Spaces; break;
    case LG_COLOR_DISPLAYS: which = Names::Displays; break;
    case LG_COLOR_VIEWS: which = Names::Views; break;
    case LG_COLOR_LOOKS: which = Names::Looks; break;
    default:
        lg::fail(lg::Status::InvalidArgument, "kind is " + std::to_string(kind) +
                                                  "; expected LG_COLOR_SPACES, _DISPLAYS, _VIEWS or _LOOKS");
    }
    return context->color()->names(which, display ? display : "");
}
}  // namespace

lg_status lg_color_name_count(lg_context* context, int32_t kind, const char* display, size_t* count) {
    return guard(__func__, [&] {
        require(count, "count");
        *count = colorNames(context, kind, display).size();
    });
}

lg_status lg_color_name(lg_context* context, int32_t kind, const char* display, size_t index, const char** name) {
    return guard(__func__, [&] {
        require(name, "name");
        const auto& names = colorNames(context, kind, display);
        if (index >= names.size())
            lg::fail(lg::Status::InvalidArgument, "index " + std::to_string(index) + " is out of range (count " +
                                                      std::to_string(names.size()) + ")");
        *name = names[index].c_str();
    });
}

lg_status lg_params_create(lg_params** out) {
    return guard(__func__, [&] {
        require(out, "out");
        *out = new lg_params();
    });
}

lg_status lg_params_destroy(lg_params* params) {
    return guard(__func__, [&] { delete params; });
}

lg_status lg_params_set_int(lg_params* params, const char* name, int64_t value) {
    return guard(__func__, [&] {
        require(params, "params");
        require(name, "name");
        params->dict.setInt(name, value);
    });
}

lg_status lg_params_set_float(lg_params* params, const char* name, double value) {
    return guard(__func__, [&] {
        require(params, "params");
        require(name, "name");
        params->dict.setFloat(name, value);
    });
}

lg_status lg_params_set_float3(lg_params* params, const char* name, double x, double y, double z) {
    return guard(__func__, [&] {
        require(params, "params");
        require(name, "name");
        params->dict.setFloat3(name, {x, y, z});
    });
}

lg_status lg_params_set_string(lg_params* params, const char* name, const char* value) {
    return guard(__func__, [&] {
        require(params, "params");
        require(name, "name");
        require(value, "value");
        params->dict.setString(name, value);
    });
}

lg_status lg_params_unset(lg_params* params, const char* name) {
    return guard(__func__, [&] {
        require(params, "params");
        require(name, "name");
        params->dict.unset(name);
    });
}

lg_status lg_param_count(size_t* out_count) {
    return guard(__func__, [&] {
        require(out_count, "out_count");
        *out_count = lg::paramRegistry().size();
    });
}

namespace {
const lg::ParamSpec& entryAt(size_t index) {
    const auto& registry = lg::paramRegistry();
    if (index >= registry.size())
        lg::fail(lg::Status::InvalidArgument, "parameter index " + std::to_string(index) +
                                                  " is out of range (count " + std::to_string(registry.size()) + ")");
    return registry[index];
}
}  // namespace

lg_status lg_param_describe(size_t index, const char** scope, const char** name, lg_param_type* type,
                            const char** doc) {
    return guard(__func__, [&] {
        const lg::ParamSpec& spec = entryAt(index);
        if (scope) *scope = spec.scope;
        if (name) *name = spec.name;
        if (type) *type = lg_param_type(spec.type);
        if (doc) *doc = spec.doc;
    });
}

lg_status lg_param_bounds(size_t index, double* min_value, double* max_value) {
    return guard(__func__, [&] {
        const lg::ParamSpec& spec = entryAt(index);
        if (min_value) *min_value = spec.minValue;
        if (max_value) *max_value = spec.maxValue;
    });
}

lg_status lg_param_default(size_t index, double out3[3], const char** out_string) {
    return guard(__func__, [&] {
        const lg::ParamSpec& spec = entryAt(index);
        if (out3)
            for (int i = 0; i < 3; ++i) out3[i] = spec.defaults[i];
        if (out_string) *out_string = spec.defaultString;
    });
}

}  // extern "C"
