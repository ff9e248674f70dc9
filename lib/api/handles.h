// The C boundary's handle types and the exception firewall every entry point goes through.
// api/ translates and validates; it holds no algorithm.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "lightgraph.h"

#include "core/context.h"
#include "core/error.h"
#include "core/params.h"
#include "graph/graph.h"
#include "image/color.h"
#include "msg/msg.h"
#include "scene/camera.h"
#include "scene/lights.h"
#include "scene/scene.h"
#include "volume/volume.h"

// Reference counting shared by every handle: created with one reference.
struct lg_refcounted {
    std::atomic<int> references{1};
    virtual ~lg_refcounted() = default;
};

struct lg_context : lg_refcounted {
    lg::Context context;

    // The colour config objects are made under: loaded on first use ($OCIO, else the built-in
    // one) or set by lg_context_set_color_config. Configs it replaces stay alive with the
    // context, so that names the API handed out of them stay valid.
    std::shared_ptr<const lg::ColorConfig> color() {
        std::lock_guard<std::mutex> lock(colorMutex_);
        if (!color_) color_ = lg::ColorConfig::load("");
        return color_;
    }
    void setColor(std::shared_ptr<const lg::ColorConfig> config) {
        std::lock_guard<std::mutex> lock(colorMutex_);
        if (color_) retiredColors_.push_back(color_);
        color_ = std::move(config);
    }

private:
    std::mutex colorMutex_;
    std::shared_ptr<const lg::ColorConfig> color_;
    std::vector<std::shared_ptr<const lg::ColorConfig>> retiredColors_;
};
struct lg_params {
    lg::ParamDict dict;
};
struct lg_volume : lg_refcounted {
    std::shared_ptr<const lg::Volume> volume;
};
struct lg_light : lg_refcounted {
    std::shared_ptr<const lg::Light> light;
    std::string workingSpace;  // the space its colours were converted into
};
struct lg_scene : lg_refcounted {
    std::shared_ptr<const lg::Scene> scene;
};
struct lg_camera : lg_refcounted {
    std::shared_ptr<const lg::Camera> camera;
};
struct lg_graph : lg_refcounted {
    std::shared_ptr<const lg::Graph> graph;
};
struct lg_msg : lg_refcounted {
    std::shared_ptr<const lg::Msg> msg;
};
struct lg_vdb_info {
    std::vector<lg::VdbGridInfo> grids;
};

namespace lg::api {

void setLastError(const std::string& message);
void clearLastError();

// Runs one entry point's body: maps every exception to a status and a per-thread message.
template <typename F>
lg_status guard(const char* function, F&& body) noexcept {
    try {
        clearLastError();
        body();
        return LG_OK;
    } catch (const lg::Error& e) {
        setLastError(std::string(function) + ": " + e.what());
        return lg_status(e.status());
    } catch (const std::bad_alloc&) {
        setLastError(std::string(function) + ": out of memory");
        return LG_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception& e) {
        setLastError(std::string(function) + ": internal error: " + e.what());
        return LG_ERROR_INTERNAL;
    } catch (...) {
        setLastError(std::string(function) + ": internal error (unknown exception)");
        return LG_ERROR_INTERNAL;
    }
}

inline void require(const void* pointer, const char* name) {
    if (!pointer) lg::fail(lg::Status::InvalidArgument, std::string("'") + name + "' is NULL");
}

template <typename Handle>
lg_status retain(const char* function, Handle* handle) {
    return guard(function, [&] {
        require(handle, "handle");
        handle->references.fetch_add(1, std::memory_order_relaxed);
    });
}

template <typename Handle>
lg_status release(const char* function, Handle* handle) {
    return guard(function, [&] {
        if (handle && handle->references.fetch_sub(1, std::memory_order_acq_rel) == 1) delete handle;
    });
}

const lg::ParamDict* dictOf(const lg_params* params);

}  // namespace lg::api
