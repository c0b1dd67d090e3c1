#include "strobe_clip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "panflow/io/video.hpp"
#include "panflow/sim/kinematics.hpp"
#include "thumbnail.hpp"

namespace panflow::app {

namespace {

class StrobeClipSink final : public FrameSink {
 public:
  StrobeClipSink(const io::Scene& scene, const sim::SimConfig& config, std::string path,
                 double period, long first_period, long stride, long frames)
      : painter_(scene, config),
        path_(std::move(path)),
        drive_start_(config.pan.drive_start),
        period_(period),
        m_(first_period),
        stride_(stride),
        frames_left_(frames) {}

  // The same arithmetic as PeriodSink's marks, so both ask for the same instants.
  double nextTime() const override {
    return frames_left_ > 0 ? drive_start_ + static_cast<double>(m_) * period_
                            : std::numeric_limits<double>::infinity();
  }

  void consume(const sim::Frame& frame) override {
    Image image = painter_.draw(frame);
    // yuv420p needs even sizes: pad with the background.
    if (image.width % 2 || image.height % 2) {
      Image even(image.width + image.width % 2, image.height + image.height % 2,
                 {255, 255, 255, 255});
      for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) even.set(x, y, image.at(x, y));
      image = std::move(even);
    }
    if (!encoder_)
      encoder_ = std::make_unique<io::VideoEncoder>(path_, image.width, image.height, kClipFps, 28,
                                                    "veryfast");
    encoder_->add(image);
    m_ += stride_;
    --frames_left_;
  }

  void commit() override {
    if (encoder_) encoder_->finish();
  }

 private:
  ThumbnailPainter painter_;
  std::string path_;
  double drive_start_, period_;
  long m_, stride_, frames_left_;
  std::unique_ptr<io::VideoEncoder> encoder_;
};

}  // namespace

std::unique_ptr<FrameSink> makeStrobeClipSink(const io::Scene& scene, const sim::SimConfig& config,
                                              const std::string& path, double transient,
                                              double t_end) {
  const double period = sim::PanKinematics(config.pan).period();
  if (!std::isfinite(period) || !(period > 0)) return nullptr;
  const double drive_start = config.pan.drive_start;
  // The first mark at or after the end of the transient (PeriodSink's first_mark).
  const auto first = static_cast<long>(std::max(0.0, std::ceil(transient / period - 1e-9)));
  const auto last = static_cast<long>(std::floor((t_end - drive_start) / period + 1e-9));
  if (last < first) return nullptr;
  const long available = last - first + 1;
  const long stride = (available + kClipMaxFrames - 1) / kClipMaxFrames;
  const long frames = (available + stride - 1) / stride;
  return std::make_unique<StrobeClipSink>(scene, config, path, period, first, stride, frames);
}

}  // namespace panflow::app
