#include "talon/sim/render.h"

#include <GL/osmesa.h>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::sim {

struct FrameRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext render;
  bool ready = false;
};

FrameRenderer::FrameRenderer(const Simulator&, const std::string& directory, double grasp_time_s,
                             int width, int height)
    : FrameRenderer(directory, FrameWindow{grasp_time_s - 1.0, grasp_time_s + 1.0, 0.1}, width,
                    height) {}

FrameRenderer::FrameRenderer(const std::string& directory, const FrameWindow& window, int width,
                             int height)
    : gl_(std::make_unique<Gl>()),
      directory_(directory),
      window_(window),
      width_(width),
      height_(height) {
  if (!(window_.period_s > 0.0)) throw InputError("frames: the period must be positive");
  std::filesystem::create_directories(directory_);
}

FrameRenderer::~FrameRenderer() {
  if (gl_->ready) {
    mjr_freeContext(&gl_->render);
    mjv_freeScene(&gl_->scene);
  }
  if (gl_->context != nullptr) OSMesaDestroyContext(gl_->context);
}

void FrameRenderer::observe(const mjModel_* model, const mjData_* data, double t) {
  const double from = window_.from_s, to = window_.to_s, period = window_.period_s;
  if (t < from - 1e-9 || t > to + 1e-9) return;
  const long slot = std::lround((t - from) / period);
  if (slot == last_slot_ || std::abs((t - from) - period * slot) > 0.006) return;
  last_slot_ = slot;
  const mjModel* m = model;
  const mjData* d = data;
  if (!gl_->ready) {
    gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    if (gl_->context == nullptr)
      throw InputError("--frames: OSMesa could not create a rendering context");
    gl_->buffer.resize(static_cast<std::size_t>(width_) * height_ * 4);
    if (!OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_))
      throw InputError("--frames: OSMesa could not bind the frame buffer");
    mjv_defaultScene(&gl_->scene);
    mjv_makeScene(m, &gl_->scene, 2000);
    mjv_defaultCamera(&gl_->camera);
    mjv_defaultOption(&gl_->option);
    mjr_defaultContext(&gl_->render);
    mjr_makeContext(m, &gl_->render, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &gl_->render);
    gl_->ready = true;
  }
  const int body = mj_name2id(m, mjOBJ_BODY, window_.body.c_str());
  if (body < 0) throw InputError("frames: the model has no body '" + window_.body + "'");
  gl_->camera.type = mjCAMERA_FREE;
  gl_->camera.azimuth = 90.0;  // looking along +y: x to the right, z up
  gl_->camera.elevation = window_.elevation_deg;
  gl_->camera.distance = window_.distance_m;
  for (int k = 0; k < 3; ++k)
    gl_->camera.lookat[k] = d->xpos[3 * body + k];
  gl_->camera.lookat[2] += window_.lift_m;
  mjv_updateScene(m, const_cast<mjData*>(d), &gl_->option, nullptr, &gl_->camera, mjCAT_ALL,
                  &gl_->scene);
  const mjrRect viewport = {0, 0, width_, height_};
  mjr_render(viewport, &gl_->scene, &gl_->render);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(width_) * height_ * 3);
  mjr_readPixels(rgb.data(), nullptr, viewport, &gl_->render);
  // PPM, top row first (OpenGL reads bottom-up).
  std::string ppm = fmt::format("P6\n{} {}\n255\n", width_, height_);
  for (int row = height_ - 1; row >= 0; --row)
    ppm.append(
        reinterpret_cast<const char*>(rgb.data()) + static_cast<std::size_t>(row) * width_ * 3,
        width_ * 3);
  const long ms = std::lround(1000.0 * t);
  writeFileAtomic(fmt::format("{}/frame_{:+06d}.ppm", directory_, ms), ppm);
  ++written_;
}

}  // namespace talon::sim
