/*
 * lightgraph.h — the public C API of liblightgraph.
 *
 * liblightgraph renders heterogeneous participating media (smoke, clouds, fire, snow stored as
 * OpenVDB grids): single scattering by ray marching, multiple scattering by the LightGraph
 * method. This header is the whole public API: C99, opaque handles, fixed-width status codes.
 *
 * Rules that hold for every function below:
 *  - Every call returns an lg_status; outputs go through pointer arguments.
 *  - On failure, lg_last_error() returns a message for the calling thread naming what was wrong.
 *  - Handles are reference counted: *_retain adds a reference, *_release drops one; releasing
 *    NULL is a no-op. Objects keep what they were created from alive (a scene retains its
 *    volume and lights), so callers may release their own references at any time.
 *  - Volumes, lights, cameras and scenes are immutable once created: any number of host threads
 *    may use them at once (lg_render_tile included). lg_params and lg_context are not
 *    thread-safe to modify while another thread uses them.
 *  - Parameters are set by name on an lg_params dictionary and validated by the call that
 *    receives them against one registry (see "Parameter registry"); `lightgraph params` lists it.
 *
 * Units: lengths in world units; absorption and scattering are per world length per unit
 * density; distant-light intensity is irradiance, point-light intensity is radiant intensity,
 * environment maps are radiance. Angles are in degrees.
 */
#ifndef LIGHTGRAPH_H
#define LIGHTGRAPH_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(LG_BUILDING_LIBRARY)
#    define LG_API __declspec(dllexport)
#  else
#    define LG_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define LG_API __attribute__((visibility("default")))
#else
#  define LG_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ============================================================================================
 * Version
 * ========================================================================================== */

#define LG_VERSION_MAJOR 0
#define LG_VERSION_MINOR 5
#define LG_VERSION_PATCH 0
/* Encoded as MAJOR*10000 + MINOR*100 + PATCH. */
#define LG_VERSION_NUMBER (LG_VERSION_MAJOR * 10000 + LG_VERSION_MINOR * 100 + LG_VERSION_PATCH)

/* Returns the version the library was built as, encoded like LG_VERSION_NUMBER. Since 0.1. */
LG_API uint32_t lg_version(void);

/* Returns the version as a static string, e.g. "0.1.0". Never NULL. Since 0.1. */
LG_API const char* lg_version_string(void);

/* ============================================================================================
 * Status codes and errors
 * ========================================================================================== */

typedef int32_t lg_status;

#define LG_OK                      0
#define LG_ERROR_INVALID_ARGUMENT  1  /* NULL pointer, bad parameter name/type/value, bad size */
#define LG_ERROR_OUT_OF_MEMORY     2  /* an allocation failed */
#define LG_ERROR_IO                3  /* a file could not be opened, read or written */
#define LG_ERROR_FORMAT            4  /* a file is not of the expected format, or is corrupt */
#define LG_ERROR_NOT_FOUND         5  /* a named grid or entry does not exist */
#define LG_ERROR_UNSUPPORTED       6  /* valid input that this version cannot handle
                                         (non-float grid, non-uniform voxels, ...) */
#define LG_ERROR_CANCELLED         7  /* the progress callback asked to stop */
#define LG_ERROR_INTERNAL          8  /* a bug: please report it with lg_last_error() */
/* 9..99 reserved for future errors; 100..199 reserved for experimental features. */

/* Returns a static, human-readable name for a status ("LG_ERROR_IO", ...). Never NULL. */
LG_API const char* lg_status_string(lg_status status);

/* Returns the message of the last failed call on the calling thread ("" if none). The pointer
 * stays valid until the next lg_* call on this thread. Never NULL. Since 0.1. */
LG_API const char* lg_last_error(void);

/* ============================================================================================
 * Context: threads, logging, progress and cancellation
 * ========================================================================================== */

typedef struct lg_context lg_context;

#define LG_LOG_DEBUG   0
#define LG_LOG_INFO    1
#define LG_LOG_WARNING 2
#define LG_LOG_ERROR   3

/* Receives library log messages at or above the context's level. May be called from any thread;
 * calls are serialised by the library. */
typedef void (*lg_log_fn)(void* user, int32_t level, const char* message);

/* Receives progress of a long call: `stage` names the stage ("render", ...), `fraction` is in
 * [0, 1]. Return 0 to continue, non-zero to cancel: the call then returns LG_ERROR_CANCELLED and
 * leaves every object valid. May be called from any thread; calls are serialised. */
typedef int32_t (*lg_progress_fn)(void* user, const char* stage, double fraction);

/* Creates a context. Default: all hardware threads, no log or progress callback.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT if out is NULL. Since 0.1. */
LG_API lg_status lg_context_create(lg_context** out);
LG_API lg_status lg_context_retain(lg_context* context);
LG_API lg_status lg_context_release(lg_context* context);

/* Sets the number of worker threads used by calls on this context (0 = all hardware threads).
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT if context is NULL or threads < 0. Since 0.1. */
LG_API lg_status lg_context_set_threads(lg_context* context, int32_t threads);

/* Sets (or clears, with fn = NULL) the log callback and its minimum level. Since 0.1. */
LG_API lg_status lg_context_set_log_callback(lg_context* context, lg_log_fn fn, void* user,
                                             int32_t min_level);

/* Sets (or clears, with fn = NULL) the progress callback. Since 0.1. */
LG_API lg_status lg_context_set_progress_callback(lg_context* context, lg_progress_fn fn,
                                                  void* user);

/* Sets the memory (bytes) a call on this context may plan to keep (0 = no limit, the default).
 * lg_graph_create and lg_msg_bake (and, since 0.5, lg_volume_open — from the nodes the file
 * declares, before reading them — lg_volume_create_procedural and lg_volume_create_dense)
 * estimate what they would keep before allocating it and refuse with LG_ERROR_INVALID_ARGUMENT,
 * the message giving the estimate, when it is above. Since 0.1. */
LG_API lg_status lg_context_set_memory_limit(lg_context* context, uint64_t bytes);

/* ============================================================================================
 * Colour management (OpenColorIO)
 * ========================================================================================== */

/* Loads the OpenColorIO config that colours are managed by on this context: `path` names a .ocio
 * file; NULL or "" restores the default ($OCIO when set, else the library's built-in config:
 * linear Rec.709 scene, sRGB display). Rendering happens in the config's scene_linear role, the
 * working space. Objects created afterwards convert every colour they take into it, once: light
 * colours and environment maps (lg_light_create), volume colours and emission-ramp colours
 * (lg_scene_create); previews and EXRs (lg_image_write) are transformed out of it. Objects made
 * before keep the working space they were made in; lg_scene_create refuses lights of another,
 * naming both. Without this call the default config is loaded on first use.
 * @return LG_OK; LG_ERROR_IO (unreadable file); LG_ERROR_FORMAT (not a valid config);
 *   LG_ERROR_INVALID_ARGUMENT (NULL context, a config without a scene_linear role). Since 0.3. */
LG_API lg_status lg_context_set_color_config(lg_context* context, const char* path);

/* The context's config: where it came from (its path, or "built-in") and the name of its working
 * space (e.g. "Linear Rec.709", "ACEScg"). Either output may be NULL. The strings stay valid as
 * long as the context. @return LG_OK; LG_ERROR_INVALID_ARGUMENT; the config's load errors
 * (see lg_context_set_color_config). Since 0.3. */
LG_API lg_status lg_context_color_config(lg_context* context, const char** source,
                                         const char** working_space);

/* What lg_color_name lists. */
#define LG_COLOR_SPACES   0 /* colour spaces, for the *color_space parameters */
#define LG_COLOR_DISPLAYS 1 /* displays, for the image parameter "display" */
#define LG_COLOR_VIEWS    2 /* views of a display, for "view" */
#define LG_COLOR_LOOKS    3 /* looks, for "look" */

/* The number of names of a kind in the context's config, and the name at `index` (in the
 * config's order; valid as long as the context). `display` selects the display whose views
 * LG_COLOR_VIEWS lists (NULL or "" for the default display) and is ignored otherwise.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (unknown kind or display, index out of range). Since 0.3. */
LG_API lg_status lg_color_name_count(lg_context* context, int32_t kind, const char* display,
                                     size_t* count);
LG_API lg_status lg_color_name(lg_context* context, int32_t kind, const char* display, size_t index,
                               const char** name);

/* ============================================================================================
 * Parameters: a dictionary of named, typed values
 * ========================================================================================== */

typedef struct lg_params lg_params;

typedef int32_t lg_param_type;
#define LG_PARAM_INT    0
#define LG_PARAM_FLOAT  1
#define LG_PARAM_FLOAT3 2
#define LG_PARAM_STRING 3

/* Creates an empty dictionary. Since 0.1. */
LG_API lg_status lg_params_create(lg_params** out);
/* Destroys a dictionary (not reference counted: the receiving call copies what it needs). */
LG_API lg_status lg_params_destroy(lg_params* params);

/* Set a value. The name must exist in the registry (else LG_ERROR_INVALID_ARGUMENT with a
 * suggestion) and the type must match (an int may be given for a float parameter). Non-finite
 * floats are refused at once. Ranges are checked by the call that receives the dictionary.
 * Setting a name again replaces its value. Since 0.1. */
LG_API lg_status lg_params_set_int(lg_params* params, const char* name, int64_t value);
LG_API lg_status lg_params_set_float(lg_params* params, const char* name, double value);
LG_API lg_status lg_params_set_float3(lg_params* params, const char* name, double x, double y,
                                      double z);
LG_API lg_status lg_params_set_string(lg_params* params, const char* name, const char* value);
/* Removes a value (no-op if absent). */
LG_API lg_status lg_params_unset(lg_params* params, const char* name);

/* ============================================================================================
 * Parameter registry: every parameter the library knows, with type, default, range and doc
 * ========================================================================================== */

/* Scopes name the object that consumes a parameter. */
#define LG_SCOPE_VOLUME      "volume"      /* lg_volume_open */
#define LG_SCOPE_PROCEDURAL  "procedural"  /* lg_volume_create_procedural */
#define LG_SCOPE_SHADING     "shading"     /* lg_scene_create */
#define LG_SCOPE_LIGHT       "light"       /* lg_light_create */
#define LG_SCOPE_CAMERA      "camera"      /* lg_camera_create */
#define LG_SCOPE_GRAPH       "graph"       /* lg_graph_create */
#define LG_SCOPE_MSG         "msg"         /* lg_msg_bake */
#define LG_SCOPE_RENDER      "render"      /* lg_render_tile */
#define LG_SCOPE_IMAGE       "image"       /* lg_image_write */

/* Number of registry entries. Since 0.1. */
LG_API lg_status lg_param_count(size_t* out_count);

/* Describes entry `index` (< count). Any output pointer may be NULL. Strings are static.
 * `scope` is one of the LG_SCOPE_* strings; a name is unique within its scope.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT if index is out of range. Since 0.1. */
LG_API lg_status lg_param_describe(size_t index, const char** scope, const char** name,
                                   lg_param_type* type, const char** doc);

/* Valid range of entry `index` (inclusive; for float3, per component; for strings, 0..0). */
LG_API lg_status lg_param_bounds(size_t index, double* min_value, double* max_value);

/* Default of entry `index`: numbers in out3 (int and float use out3[0]); strings in out_string
 * (static). Either pointer may be NULL. */
LG_API lg_status lg_param_default(size_t index, double out3[3], const char** out_string);

/* ============================================================================================
 * Volumes
 * ========================================================================================== */

typedef struct lg_volume lg_volume;

/* Opens an OpenVDB file. Parameters (scope "volume"):
 *   density_grid  (string, default "density")      float grid of densities;
 *   emission_grid (string, default "temperature")  float grid driving emission through the
 *                 temperature ramp ("" for none). If the default name is absent the volume has
 *                 no emission; a name given explicitly must exist.
 * params may be NULL. The density grid must be a float grid with uniform voxels. Before any
 * tree is read, every size the file claims is checked against the nodes that hold it (OpenVDB
 * itself trusts them); files older than OpenVDB's format 222 (2013), or written as a stream
 * without grid offsets, are refused.
 * @return LG_OK; LG_ERROR_IO (cannot open), LG_ERROR_FORMAT (not a VDB file or corrupt),
 *   LG_ERROR_NOT_FOUND (grid missing), LG_ERROR_UNSUPPORTED (not float, non-uniform voxels),
 *   LG_ERROR_INVALID_ARGUMENT (NULL pointer, bad parameter). Since 0.1. */
LG_API lg_status lg_volume_open(lg_context* context, const char* path, const lg_params* params,
                                lg_volume** out);

/* Creates a volume from dense float arrays of nx*ny*nz values in x-fastest order:
 * value(i, j, k) = data[i + nx * (j + ny * k)]. Voxel (i, j, k) has its centre at world
 * origin + voxel_size * (i, j, k). `emission` may be NULL. Values are copied; zeros become
 * inactive (background). NaN or infinite values are refused.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT for NULL data, non-positive or absurd dimensions,
 *   a non-positive or non-finite voxel size, non-finite values. Since 0.1. */
LG_API lg_status lg_volume_create_dense(lg_context* context, const float* density,
                                        const float* emission, int32_t nx, int32_t ny,
                                        int32_t nz, double voxel_size, const double origin[3],
                                        lg_volume** out);

/* Creates a built-in, deterministic procedural volume. kind "cloud": a cumulus-like cloud with
 * fractal detail, centred at the origin, 2 world units across (+Y up). Parameters (scope
 * "procedural"): resolution (voxels across, default 128), seed. params may be NULL. Since 0.1. */
LG_API lg_status lg_volume_create_procedural(lg_context* context, const char* kind,
                                             const lg_params* params, lg_volume** out);

/* Writes the volume's grids to an OpenVDB file (density as its grid name, emission likewise;
 * dense and procedural volumes name them "density" and "temperature"), so that
 * lg_volume_open reads it back. Useful to export procedural or dense volumes to other tools.
 * @return LG_OK; LG_ERROR_IO (cannot write); LG_ERROR_INVALID_ARGUMENT (NULL). Since 0.1. */
LG_API lg_status lg_volume_write(const lg_volume* volume, const char* path);

LG_API lg_status lg_volume_retain(lg_volume* volume);
LG_API lg_status lg_volume_release(lg_volume* volume);

/* World-space bounding box of the active density voxels (voxel centres). Since 0.1. */
LG_API lg_status lg_volume_bounds(const lg_volume* volume, double min_out[3], double max_out[3]);
/* Uniform voxel size of the density grid, in world units. Since 0.1. */
LG_API lg_status lg_volume_voxel_size(const lg_volume* volume, double* out);
/* Number of active density voxels. Since 0.1. */
LG_API lg_status lg_volume_active_voxels(const lg_volume* volume, uint64_t* out);
/* 1 if the volume has an emission grid with active voxels, else 0. Since 0.1. */
LG_API lg_status lg_volume_has_emission(const lg_volume* volume, int32_t* out);

/* The density grid's index lattice: the inclusive minimum and the dimensions of the box of its
 * active voxels (all zero for an empty volume), and the affine map from index space to world,
 * row-major 4x4 (world = M (i, j, k, 1)^T; voxel centres are at integer indices). Any output
 * may be NULL. Since 0.1. */
LG_API lg_status lg_volume_index_box(const lg_volume* volume, int32_t index_min[3], int32_t dims[3],
                                     double index_to_world[16]);

/* Copies raw values of a grid (before any shading multiplier) over the index box
 * [index_min, index_min + dims) of the density lattice into `out`, x fastest:
 * out[i + dims[0] * (j + dims[1] * k)] is voxel index_min + (i, j, k). `grid` is "density" or
 * "emission" (read at the density voxel centres; zeros when the volume has none).
 * `out_count` must equal dims[0] * dims[1] * dims[2]. Lets tools such as reference path tracers
 * see exactly the values we render.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, unknown grid, non-positive dims, a count that
 *   does not match or is above 2^31 values). Since 0.1. */
LG_API lg_status lg_volume_copy_dense(const lg_volume* volume, const char* grid, const int32_t index_min[3],
                                      const int32_t dims[3], float* out, size_t out_count);

/* --- Inspecting a VDB file without opening a volume ------------------------------------ */

typedef struct lg_vdb_info lg_vdb_info;

/* Reads the grid descriptors of an OpenVDB file (names, types, sizes; values for float grids).
 * @return as lg_volume_open. Since 0.1. */
LG_API lg_status lg_vdb_inspect(lg_context* context, const char* path, lg_vdb_info** out);
LG_API lg_status lg_vdb_info_release(lg_vdb_info* info);
LG_API lg_status lg_vdb_info_grid_count(const lg_vdb_info* info, size_t* out);
/* Grid `index`: name and value type ("float", "vec3s", ...) are valid while info lives; any
 * output may be NULL. voxel_size is the x voxel size; bounds are world-space active bounds
 * (all zero for an empty grid); value range is computed for float grids only (else 0, 0).
 * Every file's layout is checked before any tree is read; the trees of grids the check does
 * not cover (other than scalar and vec3 grids: bool, mask, points; instances) are not read,
 * and their active voxels and bounds are reported as 0. */
LG_API lg_status lg_vdb_info_grid(const lg_vdb_info* info, size_t index, const char** name,
                                  const char** value_type, uint64_t* active_voxels,
                                  double* voxel_size, double bounds_min[3], double bounds_max[3],
                                  double* value_min, double* value_max);

/* ============================================================================================
 * Lights
 * ========================================================================================== */

typedef struct lg_light lg_light;

/* Creates a light. `type` is "distant", "point" or "environment". Parameters (scope "light";
 * `lightgraph params` has the full list):
 *   distant:     direction (float3, the direction light travels), color, intensity (irradiance)
 *   point:       position, color, intensity (radiant intensity; irradiance falls as 1/d^2)
 *   environment: map (path of a lat-long image: EXR, or any format OpenImageIO reads, loaded
 *                as lg_image_write says; "" for constant), color,
 *                intensity (radiance scale), rotation (float3, degrees), samples
 * Colours are converted into the context's working space (lg_context_set_color_config): `color`
 * from "color_space" ("" for the working space), the map from "map_color_space" ("" for the
 * file's: its metadata, e.g. an EXR's colorSpace or sRGB for an 8-bit PNG, else the config's file
 * rules), before the map is importance-sampled.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (unknown type, parameter not for this type, bad
 *   value, a colour space the config lacks), LG_ERROR_IO / LG_ERROR_FORMAT (map unreadable),
 *   LG_ERROR_UNSUPPORTED (a non-EXR map without the OpenImageIO module). Since 0.1. */
LG_API lg_status lg_light_create(lg_context* context, const char* type, const lg_params* params,
                                 lg_light** out);
LG_API lg_status lg_light_retain(lg_light* light);
LG_API lg_status lg_light_release(lg_light* light);

/* ============================================================================================
 * Scenes: a volume, its shading and its lights
 * ========================================================================================== */

typedef struct lg_scene lg_scene;

/* Creates a scene from a volume, `light_count` lights (may be 0) and shading parameters
 * (scope "shading": density_scale, density_max, shadow_density_scale, absorption, scattering,
 * volume_color, emission_scale, temperature ramp ...). params may be NULL. The colours
 * volume_color, scatter_tint and the emission ramp's are converted from "color_space" ("" for the
 * working space) into the context's working space; absorption and scattering are coefficients of
 * the working space's channels and are not. The scene renders in the context's working space.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL volume, NULL light in the list, bad parameter,
 *   a light made under another working space). Since 0.1. */
LG_API lg_status lg_scene_create(lg_context* context, lg_volume* volume,
                                 lg_light* const* lights, size_t light_count,
                                 const lg_params* params, lg_scene** out);
LG_API lg_status lg_scene_retain(lg_scene* scene);
LG_API lg_status lg_scene_release(lg_scene* scene);

/* ============================================================================================
 * Cameras
 * ========================================================================================== */

typedef struct lg_camera lg_camera;

/* Creates a perspective pinhole camera looking down its -Z axis, +Y up. Parameters (scope
 * "camera"): position; either look_at (+ up) or rotation (Euler degrees, X then Y then Z);
 * focal_length (mm, with sensor_width, default 36 mm) or fov (horizontal, degrees).
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (look_at together with rotation, look_at equal to
 *   position, up parallel to the view direction, fov together with focal_length, ...). */
LG_API lg_status lg_camera_create(lg_context* context, const lg_params* params, lg_camera** out);
LG_API lg_status lg_camera_retain(lg_camera* camera);
LG_API lg_status lg_camera_release(lg_camera* camera);

/* ============================================================================================
 * Multiple scattering: create-graph, bake-MSG, the emission lookup and the MSG cache
 *
 * lg_graph_create throws λ random graphs into the volume and finds the least-occluded paths
 * between their vertices; it depends on the volume and the extinction only. lg_msg_bake lights
 * the vertices, diffuses the light along the paths and splats it into a sparse, coarse RGB grid
 * (the MSG). When only the lights change, bake again with the same graph. Both are
 * deterministic: results depend on the inputs and seeds, never on the thread count.
 * ========================================================================================== */

typedef struct lg_graph lg_graph;
typedef struct lg_msg lg_msg;

/* Builds the graphs of a scene (its lights are ignored). Parameters (scope "graph"):
 * iterations, points, max_edges, connection_radius, scatter_density_scale, ... params may be NULL.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, bad parameter, empty volume);
 *   LG_ERROR_CANCELLED. Since 0.1. */
LG_API lg_status lg_graph_create(lg_context* context, const lg_scene* scene, const lg_params* params,
                                 lg_graph** out);
LG_API lg_status lg_graph_retain(lg_graph* graph);
LG_API lg_status lg_graph_release(lg_graph* graph);

/* Number of iterations (graphs). */
LG_API lg_status lg_graph_iteration_count(const lg_graph* graph, size_t* out);
/* Statistics of iteration `iteration`; any output may be NULL. `spacing` is the final minimum
 * distance between its points (world units). */
LG_API lg_status lg_graph_iteration_stats(const lg_graph* graph, size_t iteration, uint64_t* points,
                                          uint64_t* edges, uint64_t* components, double* spacing);
/* CPU seconds spent in a stage, summed over iterations: "points", "edges" (connection and
 * marching) or "paths" (shortest paths). */
LG_API lg_status lg_graph_stage_seconds(const lg_graph* graph, const char* stage, double* seconds);
/* Bytes the graph keeps in memory (points, edges, cached path depths). */
LG_API lg_status lg_graph_retained_bytes(const lg_graph* graph, uint64_t* bytes);
/* Writes iteration `iteration` as an ASCII PLY file (vertices and edges, with each edge's
 * density depth; with `msg`, also each vertex's received and diffused light). */
LG_API lg_status lg_graph_write_ply(const lg_graph* graph, const lg_msg* msg, size_t iteration,
                                    const char* path);

/* Bakes an MSG from a graph, lit by the lights of `scene` (NULL: the graph's scene). The scene
 * must share the graph's volume handle's volume and its density_scale, density_max,
 * shadow_density_scale, absorption and scattering. Parameters (scope "msg"): grid_factor,
 * points_per_kernel, ... params may be NULL. With shadow_cache "on" (default) vertex lighting
 * reads the scene's light caches, built here if no render has built them yet (counted against
 * the context's memory limit like the bake: above it, INVALID_ARGUMENT naming their size) and
 * kept with the scene for later renders.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT; LG_ERROR_CANCELLED. Since 0.1. */
LG_API lg_status lg_msg_bake(lg_context* context, const lg_graph* graph, const lg_scene* scene,
                             const lg_params* params, lg_msg** out);
LG_API lg_status lg_msg_retain(lg_msg* msg);
LG_API lg_status lg_msg_release(lg_msg* msg);

/* MSG voxel size (world units) and number of active voxels; outputs may be NULL. */
LG_API lg_status lg_msg_info(const lg_msg* msg, double* voxel_size, uint64_t* active_voxels);
/* CPU seconds of a bake stage: "lighting", "diffusion" (summed over iterations) or
 * "rasterization" (wall clock). 0 for an MSG read from a file. */
LG_API lg_status lg_msg_stage_seconds(const lg_msg* msg, const char* stage, double* seconds);
/* What the bake's path-traced probes measured (scope "msg" parameter calibration), by name:
 *  "probes"          number of probes (0: the MSG was not calibrated);
 *  "estimated_error" relative RMS error of the MS term at the probes, net of their own noise
 *                    (mass-weighted, over the volume: the bake's own estimate of its error).
 *                    It is the fluence's error: with an anisotropic phase the view-dependent
 *                    factor's error is not in it (docs/multiple-scattering.md);
 *  "energy_error"    relative standard error of the MS energy the probes measured;
 *  "graph_ratio"     the probes' MS energy / the graph's estimate before correction (luminance);
 *  "graph_error"     estimated_error of the uncorrected graph estimate scaled by graph_ratio;
 *  "ms_to_single"    multiply / singly scattered fluence at the probes;
 *  "skipped"         1 when that ratio was below skip_below and no light was diffused, else 0;
 *  "seconds"         wall clock of probes and correction.
 * Kept in the MSG's .vdb file, so an MSG read back reports the same figures.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, unknown figure). Since 0.2. */
LG_API lg_status lg_msg_quality(const lg_msg* msg, const char* figure, double* value);
/* The density response g that the probes fitted: LG_MSG_RADIANCE and LG_MSG_EMISSION are the
 * raw grid times g(ρ), ρ the scaled density at the point; g is piecewise linear in ln ρ between
 * `count` knots (ln ρ increasing, factor ≥ 0) and constant beyond them; count 0 means g = 1.
 * For hosts that shade the raw grid themselves (the contrast response of LG_MSG_RADIANCE is not
 * among these knots: such a host leaves it out). Call
 * with NULL arrays to learn count, then with arrays of count floats each.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL msg or count). Since 0.2. */
LG_API lg_status lg_msg_density_response(const lg_msg* msg, size_t* count, float* log_density, float* factor);
/* The bake's path-traced probes, kept when the msg parameter keep_probes is "on" (for analysing
 * the estimate against them: bench/trade/probe_bins.py), one field at a time, `components`
 * floats per probe, probe after probe:
 *  "position"          3: world position;
 *  "fluence"           3: multiply scattered fluence, the mean of the probe's two walks (RGB);
 *  "fluence_variance"  3: the variance of that mean, from the two walks' difference;
 *  "direct"            3: singly scattered (direct) fluence;
 *  "openness"          1: mean transmittance to the outside over 26 directions through the MSG
 *                         voxels' mean density (what the openness response is a function of);
 * and with an anisotropic phase (L = the lights whose low orders the MSG holds apart):
 *  "flux"              3: net flux F of the multiply scattered light (luminance, world axes);
 *  "low_fluence"       L: each light's light scattered at most twice (luminance fluence);
 *  "low_flux"          3L: its net flux;
 *  "lookup_flux"       3: the MSG's flux ratio F/φ of the higher orders at the probe (trilinear);
 *  "lookup_low_share"  L, "lookup_low_flux" 3L: the MSG's low-order shares and flux ratios there.
 * Call with NULL `out` to learn count and components, then with out of count x components
 * floats and the same count and components.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, unknown field, sizes that differ);
 *   LG_ERROR_NOT_FOUND (no probes kept: keep_probes off, an MSG read from a file, a bake without
 *   calibration or skipped; a directional field of an isotropic bake). Since 0.5. */
LG_API lg_status lg_msg_probes(const lg_msg* msg, const char* field, size_t* count, size_t* components,
                               float* out);
/* Sum over the vertices of iteration `iteration` of the light they received and of the light
 * after diffusion (equal up to rounding: diffusion conserves energy). Baked MSGs only. */
LG_API lg_status lg_msg_vertex_energy(const lg_msg* msg, size_t iteration, double received[3],
                                      double diffused[3]);

/* --- Splitting a bake across processes (render farms) -----------------------------------
 * A bake of λ iterations may be split into pieces: piece p builds its graph with parameters
 * first_iteration = a_p and iterations = n_p, bakes it, and exports its per-iteration vertex
 * results; lg_msg_from_vertices rasterises all pieces' iterations, in global iteration order,
 * into one MSG that is bit-identical to baking the λ iterations at once with the same seeds and
 * "msg" parameters. */

/* The vertices of iteration `iteration` (0-based within this MSG) after diffusion: `count`
 * vertices, positions as 3 doubles each (world), diffused light as 3 floats each. Call with
 * NULL positions and diffused to learn count; otherwise both arrays hold 3 * count values.
 * Baked and merged MSGs only (an MSG read from a file has no vertices). Since 0.1. */
LG_API lg_status lg_msg_iteration_vertices(const lg_msg* msg, size_t iteration, size_t* count,
                                           double* positions, float* diffused);

/* Rasterises vertex results into an MSG for `scene` (the scene the pieces were baked for):
 * `iteration_count` iterations, iteration i with counts[i] vertices, stored one after another in
 * `positions` (3 doubles per vertex) and `diffused` (3 floats per vertex). Parameters: scope "msg"
 * (grid_factor, points_per_kernel, ...; the kernel holds points_per_kernel x iteration_count
 * points, as in lg_msg_bake). lg_msg_vertex_energy reports 0 received light for such an MSG.
 * The bake's probes run here (the pieces need none: calibration "off"); when they skip the bake
 * (skip_below) the vertices' light is taken as zero, as lg_msg_bake's is, so the MSG is zero.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, no iterations, absurd counts, non-finite
 *   positions, negative or non-finite values); LG_ERROR_CANCELLED. Since 0.1. */
LG_API lg_status lg_msg_from_vertices(lg_context* context, const lg_scene* scene, size_t iteration_count,
                                      const uint64_t* counts, const double* positions, const float* diffused,
                                      const lg_params* params, lg_msg** out);

/* What an MSG lookup returns at a world point x, for the scene the MSG belongs to:
 *  LG_MSG_RAW       M(x): the grid's value, trilinear: with calibration (the default since 0.2)
 *                   the multiply scattered fluence the probes measured, before the density
 *                   response; without, the graph's diffused light (albedo-weighted once).
 *  LG_MSG_RADIANCE  the multiple-scattering source radiance S(x) = M(x) · albedo · scatter_tint ·
 *                   1/(4π) · clamp(ρ(x), 0, 1)^scatter_mask_power · g(ρ(x)) · h(ρ(x)/ρ̄(x)) ·
 *                   scatter_scale, with ρ the scaled, clamped density, g the density response
 *                   (lg_msg_density_response; 1 without calibration) and h the contrast response
 *                   of ρ over its mean ρ̄ across the grid's voxel around x (the msg
 *                   parameter probe_contrast_knots; 1 without it; not exported: a host that shades
 *                   the raw grid itself leaves it out, LG_MSG_EMISSION includes it).
 *                   lg_render_tile adds T·(1 − e^{−σ_t Δ})·S per step, exactly
 *                   like an emitter of radiance S: use it where a host weights sources so.
 *  LG_MSG_EMISSION  the same as an emission coefficient per world length, σ_t(x) · S(x), for
 *                   hosts whose volume emission is per unit length (e.g. Cycles).
 * The density-masked forms give a host the look of lg_render_tile. With an anisotropic phase
 * lg_render_tile also weighs S by a directional factor per camera ray (the bake's flux grid,
 * docs/multiple-scattering.md); these lookups have no direction and return the isotropic S. */
typedef int32_t lg_msg_quantity;
#define LG_MSG_RAW      0
#define LG_MSG_RADIANCE 1
#define LG_MSG_EMISSION 2

/* Looks up one world point. Thread-safe. The first lookup of an MSG makes dense copies of its
 * grid and (RADIANCE, EMISSION) of the volume's density over its box, at most 48 MB and 16 MB
 * (larger ones are read from their trees), kept while the MSG and the volume live: lookups in
 * any order then cost a few loads each. */
LG_API lg_status lg_msg_sample(const lg_msg* msg, lg_msg_quantity quantity, const double position[3],
                               float rgb_out[3]);
/* Looks up `count` points: point k is positions[k*position_stride .. +2], its RGB goes to
 * rgb_out[k*rgb_stride .. +2] (strides in floats, >= 3). Thread-safe; equals the scalar call. */
LG_API lg_status lg_msg_sample_batch(const lg_msg* msg, lg_msg_quantity quantity, size_t count,
                                     const float* positions, int64_t position_stride, float* rgb_out,
                                     int64_t rgb_stride);

/* Writes the MSG as a .vdb file: a vec3 grid "ms" and metadata (library version, parameters,
 * seeds, the volume's name and bounds). */
LG_API lg_status lg_msg_write(const lg_msg* msg, const char* path);
/* Writes the MSG like lg_msg_write together with its volume's density (and emission) grids, in
 * the volume's own index spaces: one .vdb a host renderer loads as a volume object whose
 * vec3 attribute "ms" is the grid (e.g. Cycles), and that lg_msg_read and lg_volume_open read.
 * @return LG_OK; LG_ERROR_IO; LG_ERROR_INVALID_ARGUMENT (NULL, a volume grid named "ms"). Since 0.1. */
LG_API lg_status lg_msg_write_with_volume(const lg_msg* msg, const char* path);
/* Writes the MSG like lg_msg_write_with_volume plus a vec3 grid "ms_emission": LG_MSG_EMISSION
 * at the centre of each active voxel of the density, on the density's transform (per world
 * length, in the volume's world units). A host whose shader takes that one attribute as volume
 * emission per unit length, on camera rays only, shows lg_render_tile's multiple scattering
 * without rebuilding the density mask and response itself (with an anisotropic phase, times the
 * directional factor of docs/multiple-scattering.md, which depends on the view). One thread.
 * @return LG_OK; LG_ERROR_IO; LG_ERROR_INVALID_ARGUMENT (NULL, a volume grid named "ms",
 * "ms_flux", "ms_flux_low_<l>", "ms_low_share_<l>" or "ms_emission"). Since 0.4. */
LG_API lg_status lg_msg_write_with_emission(const lg_msg* msg, const char* path);
/* Reads an MSG written by lg_msg_write for `scene` (a scene over the same volume).
 * @return LG_OK; LG_ERROR_IO; LG_ERROR_FORMAT (not VDB, corrupt, wrong grid type, no
 *   LightGraph metadata); LG_ERROR_NOT_FOUND (no "ms" grid); LG_ERROR_INVALID_ARGUMENT (baked for
 *   a volume with other bounds, or in another working space than the scene's: the file records
 *   it, see lg_context_set_color_config). */
LG_API lg_status lg_msg_read(lg_context* context, const lg_scene* scene, const char* path, lg_msg** out);

/* ============================================================================================
 * Rendering
 * ========================================================================================== */

/* An AOV (arbitrary output variable) of the renderer. */
typedef int32_t lg_aov;
#define LG_AOV_BEAUTY    0  /* RGBA: all light plus alpha = 1 - mean transmittance */
#define LG_AOV_SINGLE    1  /* RGB: single scattering */
#define LG_AOV_MULTIPLE  2  /* RGB: multiple scattering (zero without a multiple-scattering grid) */
#define LG_AOV_EMISSION  3  /* RGB: emission */
#define LG_AOV_COUNT     4

/* Returns the number of float channels of an AOV (4 for beauty, 3 otherwise; 0 if unknown). */
LG_API int32_t lg_aov_channels(lg_aov aov);
/* Returns the layer name of an AOV ("beauty", "single", "multiple", "emission"; "" if unknown). */
LG_API const char* lg_aov_name(lg_aov aov);

/* A caller-owned float buffer for one AOV. Pixel (x, y) of the buffer's region starts at
 * data[y * row_stride + x * pixel_stride] (strides in floats; pixel_stride >= channels).
 * For lg_render_tile the region is the tile; for lg_image_write it is the whole image. */
typedef struct lg_aov_buffer {
    lg_aov aov;
    int32_t reserved; /* must be 0 */
    float* data;
    int64_t pixel_stride;
    int64_t row_stride;
} lg_aov_buffer;

/* Renders the pixels [x0, x0+tile_width) x [y0, y0+tile_height) of a width x height image
 * (row 0 at the top) into the given AOV buffers; only the AOVs listed are computed. `msg`
 * (NULL: no multiple scattering) adds its source radiance (LG_MSG_RADIANCE) along camera rays,
 * or with ms_bounces = b > 0 traces b scattering bounces from one point per camera sample and
 * then reads the MSG (noisier, closer to a path tracer as b grows). Parameters (scope "render"):
 * samples, seed, primary_step, shadow_step (voxels), cutoff, ms_bounces ... params may be NULL. The result is bit-identical for any
 * tiling, tile order and thread count. Thread-safe: tiles may be rendered concurrently.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL scene/camera/buffer data, zero or absurd image
 *   size, tile outside the image, duplicate AOV, stride too small, bad parameter);
 *   LG_ERROR_CANCELLED. Since 0.1. */
LG_API lg_status lg_render_tile(lg_context* context, const lg_scene* scene,
                                const lg_camera* camera, const lg_msg* msg,
                                const lg_params* params, int32_t width, int32_t height,
                                int32_t x0, int32_t y0, int32_t tile_width, int32_t tile_height,
                                const lg_aov_buffer* buffers, size_t buffer_count);

/* Light caches on disk. Writes the light caches that renders with `params` (scope "render":
 * shadow_cache_resolution, environment_cache_resolution, environment_cache_samples; NULL for the
 * defaults) read for `scene`, building them first unless a render or bake of the scene already
 * has, to `path`: an OpenVDB file with one grid per light, the settings and the key of the scene
 * (hashes of its density grid, its lights and its shadow medium). Another process, or a later
 * run, reads them with lg_scene_read_light_caches instead of building its own: the workers of
 * a farm, the renders of a shot that change only the camera. One thread while writing.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, bad parameters, shadow_cache = off, the
 *   caches above the context's memory limit); LG_ERROR_IO; LG_ERROR_CANCELLED. Since 0.5. */
LG_API lg_status lg_scene_write_light_caches(lg_context* context, const lg_scene* scene,
                                             const lg_params* params, const char* path);
/* Reads light caches written by lg_scene_write_light_caches into `scene` (replacing any it has
 * of the same settings): renders and bakes whose cache settings are the file's then read them
 * bit for bit as if they had built them; one with other settings builds its own and logs a
 * warning naming both (environment_cache_samples 0, auto, is a setting of its own). Refused unless the file was written for this scene's
 * density grid, lights and shadow medium (colours in its working space).
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL; built for another density grid, other lights or
 *   another shadow medium, the message says which; above the context's memory limit);
 *   LG_ERROR_IO (cannot open); LG_ERROR_FORMAT (not such a file, corrupt, values out of range);
 *   LG_ERROR_UNSUPPORTED (a newer format; or an environment light's cache of format 1, from an
 *   earlier sky gather). Since 0.5. */
LG_API lg_status lg_scene_read_light_caches(lg_context* context, const lg_scene* scene, const char* path);

/* ============================================================================================
 * Images
 * ========================================================================================== */

/* Writes whole-image AOV buffers to `path`; the format follows the extension.
 *  - .exr: every buffer as a named layer (beauty as R,G,B,A; others as <name>.R/G/B), float or
 *    half (parameter "half"), ZIP compression (parameter "compression").
 *    The file names its colour space (attribute "colorSpace") and, where its primaries are
 *    known, its "chromaticities": the context's working space, or "output_color_space", into
 *    which every layer's R, G, B (not alpha) is then converted.
 *  - .png/.jpg/.tif ...: the beauty buffer only, through the context's OpenColorIO config
 *    (lg_context_set_color_config): "exposure" (stops), then "look" and the "display"/"view"
 *    transform ("" for the config's defaults), composited over black.
 * EXRs are written by OpenEXR; every other format by OpenImageIO, which the library loads the
 * first time it needs it (the module lightgraph_oiio.so beside the library, or in a lightgraph/
 * directory beside it; $LIGHTGRAPH_IMAGE_PLUGIN overrides): processes that only write EXRs never
 * load OpenImageIO's libraries.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (bad sizes or buffers, no beauty for a preview,
 *   unknown display/view/look/colour space, the message listing the valid ones); LG_ERROR_IO
 *   (cannot write); LG_ERROR_UNSUPPORTED (a non-EXR format and the OpenImageIO module cannot be
 *   loaded: the message names where it looked). Since 0.1. */
LG_API lg_status lg_image_write(lg_context* context, const char* path, int32_t width,
                                int32_t height, const lg_aov_buffer* buffers, size_t buffer_count,
                                const lg_params* params);

/* Checks, writing nothing, that lg_image_write could write `path`: its extension names a format
 * an image writer exists for, its directory exists and is writable, and it is not a directory.
 * Call it before rendering, so that a bad output path fails at once instead of after the render.
 * @return LG_OK; LG_ERROR_INVALID_ARGUMENT (NULL, no extension, no writer for the extension);
 *   LG_ERROR_IO (the directory is missing or not writable, the path is a directory);
 *   LG_ERROR_UNSUPPORTED (as lg_image_write). Since 0.2. */
LG_API lg_status lg_image_check_path(const char* path);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* LIGHTGRAPH_H */
