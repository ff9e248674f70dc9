// Small C++ conveniences over the public C API for the command-line renderer: a failure type
// carrying the library's message and status, owning handles, and a parameter builder.
#pragma once

#include <string>
#include <utility>

#include "lightgraph.h"

// A library call failed (status and lg_last_error()), or the input named in `message` was bad.
struct Failure {
    std::string message;
    lg_status status = LG_ERROR_INVALID_ARGUMENT;
};

inline void check(lg_status status, const std::string& context = "") {
    if (status != LG_OK)
        throw Failure{(context.empty() ? "" : context + ": ") + lg_last_error(), status};
}

// Owns one reference of a handle.
template <typename T, lg_status (*Release)(T*)>
class Handle {
public:
    Handle() = default;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& other) noexcept : h_(std::exchange(other.h_, nullptr)) {}
    Handle& operator=(Handle&& other) noexcept {
        std::swap(h_, other.h_);
        return *this;
    }
    ~Handle() { Release(h_); }
    T* get() const { return h_; }
    T** out() { return &h_; }

private:
    T* h_ = nullptr;
};

using Context = Handle<lg_context, lg_context_release>;
using Volume = Handle<lg_volume, lg_volume_release>;
using Light = Handle<lg_light, lg_light_release>;
using Scene = Handle<lg_scene, lg_scene_release>;
using Camera = Handle<lg_camera, lg_camera_release>;
using Graph = Handle<lg_graph, lg_graph_release>;
using Msg = Handle<lg_msg, lg_msg_release>;

// An lg_params dictionary with chainable setters.
class Params {
public:
    Params() { check(lg_params_create(&p_)); }
    Params(const Params&) = delete;
    Params& operator=(const Params&) = delete;
    ~Params() { lg_params_destroy(p_); }
    lg_params* get() const { return p_; }
    Params& f(const char* name, double v) { check(lg_params_set_float(p_, name, v)); return *this; }
    Params& i(const char* name, int64_t v) { check(lg_params_set_int(p_, name, v)); return *this; }
    Params& f3(const char* name, double x, double y, double z) {
        check(lg_params_set_float3(p_, name, x, y, z));
        return *this;
    }
    Params& s(const char* name, const char* v) { check(lg_params_set_string(p_, name, v)); return *this; }

private:
    lg_params* p_ = nullptr;
};
