// Vision benchmark: pipeline time per frame against an OpenCV anchor in the same run, and accuracy.
// Run: build-vision/test/devices/vision/bench_vision   (from the source directory; prints its figures)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <new>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/vision/default_lab.hpp"
#include "devices/vision/evaluation.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/match.hpp"
#include "devices/vision/regions.hpp"
#include "devices/vision/sim_camera.hpp"

using namespace labseq::vision;
using labseq::Result;

// Counts heap allocations, to show the per-frame path allocates nothing after warm-up.
static long gAllocations = 0;
void* operator new(std::size_t n) {
  ++gAllocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using Clock = std::chrono::steady_clock;

// Thread CPU time: on a machine shared with builds, wall-clock time of a few-millisecond call is
// stretched by preemption far more than that of a sub-millisecond one; CPU time is not.
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Timing {
  double median;
  double min;  // least disturbed by other processes on a shared machine
};

Timing stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front()};
}

// Milliseconds per call of a and of b, interleaved so that load from other processes hits both
// alike; the allocation counts cover the calls only.
template <class A, class B>
std::pair<Timing, Timing> timeBoth(int iterations, A&& a, B&& b, long& allocA, long& allocB) {
  std::vector<double> ta(static_cast<std::size_t>(iterations));
  std::vector<double> tb(ta.size());
  allocA = allocB = 0;
  for (int i = 0; i < iterations; ++i) {
    long before = gAllocations;
    double t0 = cpuMs();
    a(i);
    ta[static_cast<std::size_t>(i)] = cpuMs() - t0;
    allocA += gAllocations - before;
    before = gAllocations;
    t0 = cpuMs();
    b(i);
    tb[static_cast<std::size_t>(i)] = cpuMs() - t0;
    allocB += gAllocations - before;
  }
  return {stats(ta), stats(tb)};
}

}  // namespace

int main() {
  cv::setNumThreads(1);  // one core for both
  Result<LabData> lab = loadLabData("scripts/models/labels.txt");
  if (!lab) {
    std::fprintf(stderr, "%s (run from the source directory)\n", lab.error().message.c_str());
    return 1;
  }
  Result<Model> model = loadModel("scripts/models/centrifuge.model");
  if (!model) {
    std::fprintf(stderr, "%s\n", model.error().message.c_str());
    return 1;
  }
  // The three centrifuge colors, as in the paper's Fig. 6.
  ColorSet three(lab->similarity);
  for (const char* c : {"blue", "yellow", "red"}) {
    (void)three.add(Color{c, *lab->colorAngle(c)});
  }
  const DeviceLayout& centrifuge = *lab->device("centrifuge");
  std::vector<YuvFrame> frames(8);
  std::vector<cv::Mat> bgr(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SimCamera cam(*lab, centrifuge, CameraModel{}, 100 + i);
    cam.setIllumination(static_cast<Illumination>(i % 4));
    cam.setDisplacement({0.002 * static_cast<double>(i), -0.0015 * static_cast<double>(i), 0.01 * static_cast<double>(i)});
    (void)cam.grab(frames[i]);
    toBgr(frames[i], bgr[i]);
  }
  const int n = 1000;

  RegionFinder finder(three);
  Matcher matcher(three, CameraModel{});
  (void)matcher.addModel(*model);
  std::vector<Region> regions;
  int matched = 0;
  const auto pipeline = [&](int i) {
    (void)finder.find(frames[static_cast<std::size_t>(i) % frames.size()], regions);
    const DeviceMatch m = matcher.match(0, regions);
    matched += m.found && m.fit.lse < matcher.params().lseLimit ? 1 : 0;
  };
  for (int i = 0; i < 20; ++i) {
    pipeline(i);  // warm-up
  }

  // Anchor: full-resolution BGR -> YUV, a U/V box per color, connected components with stats.
  cv::Mat yuv, mask, labels, stats, centroids;
  std::vector<std::pair<cv::Scalar, cv::Scalar>> boxes;
  for (int c = 0; c < three.size(); ++c) {
    const double a = three.color(c).angle;
    const double u = 128.0 + 45.0 * std::cos(a);
    const double v = 128.0 + 45.0 * std::sin(a);
    boxes.emplace_back(cv::Scalar(0, u - 25, v - 25), cv::Scalar(255, u + 25, v + 25));
  }
  long blobs = 0;
  const auto anchor = [&](int i) {
    cv::cvtColor(bgr[static_cast<std::size_t>(i) % bgr.size()], yuv, cv::COLOR_BGR2YUV);
    for (const auto& [lo, hi] : boxes) {
      cv::inRange(yuv, lo, hi, mask);
      blobs += cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    }
  };
  for (int i = 0; i < 20; ++i) {
    anchor(i);
  }
  matched = 0;
  long allocations = 0;
  long anchorAllocations = 0;
  const auto [ours, theirs] = timeBoth(n, pipeline, anchor, allocations, anchorAllocations);

  // All six colors against all the lab's models, as confirmmodel does.
  Result<ColorSet> six = lab->colorSet();
  VisionEngine engine(*six);
  (void)engine.loadModels("scripts/models");
  const auto full = [&](int i) { (void)engine.analyse(frames[static_cast<std::size_t>(i) % frames.size()]); };
  for (int i = 0; i < 20; ++i) {
    full(i);
  }
  long classifyAllocations = 0;
  long unused = 0;
  const Timing classifyAll = timeBoth(n, full, [](int) {}, classifyAllocations, unused).first;

  std::printf("vision pipeline, 640x480 frame, one core, thread CPU time, %d frames (median / min ms):\n", n);
  std::printf("  labseq (3 colors, regions, COGs, model match, 4:2:0 chroma): %.3f / %.3f ms  (%d/%d matched, %ld allocations)\n",
              ours.median, ours.min, matched, n, allocations);
  std::printf("  anchor OpenCV cvtColor + inRange + connectedComponentsWithStats x3: %.3f / %.3f ms\n", theirs.median,
              theirs.min);
  std::printf("  ratio anchor / labseq: %.1fx (medians), %.1fx (minima)\n", theirs.median / ours.median,
              theirs.min / ours.min);
  std::printf("  labseq classify (%d colors, %d models, as confirmmodel): %.3f / %.3f ms  (%ld allocations)\n",
              engine.colors().size(), engine.matcher().size(), classifyAll.median, classifyAll.min, classifyAllocations);

  const double deg = 180.0 / std::numbers::pi;
  // Accuracy with each similarity normalisation: the lab's (labels.txt: the paper's maxima of the
  // image) and the fixed constants of before; each with models taught in that normalisation
  // (teachSimulated, as the shipped ones are for the lab's choice).
  SimilarityParams fixedParams;  // Normalisation::Fixed, rxmax 64, rymax 32, f 3: labseq before issue 17
  fixedParams.normalisation = Normalisation::Fixed;
  for (const auto& [label, params] : {std::pair{"maxima of the image (the paper)", lab->similarity},
                                      std::pair{"fixed rxmax 64, rymax 32", fixedParams}}) {
    Result<ColorSet> colors = lab->colorSet(params);
    VisionEngine taught(*colors);
    for (const DeviceLayout& d : lab->devices) {
      Result<Model> m = teachSimulated(*lab, *colors, d);
      if (!m || !taught.addModel(*m)) {
        std::fprintf(stderr, "cannot teach %s\n", d.name.c_str());
        return 1;
      }
    }
    for (const double tilt : {0.0, 1.5 / deg}) {
      const auto t0 = Clock::now();
      AccuracyOptions o;
      o.maxTilt = tilt;
      const AccuracyReport r = evaluateAccuracy(*lab, taught, o);
      const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("accuracy, similarity %s, f %.1f, %zu devices x 4 illuminations x %d displacements (+-%.0f mm, +-%.0f deg, tilt +-%.1f deg), %.1f s:\n",
                  label, params.f, lab->devices.size(), o.perDeviceAndLight, o.maxShift * 1e3, o.maxRotation * deg, tilt * deg, secs);
      std::printf("  classified %d/%d, centred %d/%d, %.2f images per centermodel\n", r.classified, r.cases, r.centred,
                  r.cases, static_cast<double>(r.images) / r.cases);
      std::printf("  single image:      translation p50 %.3f mm p95 %.3f mm, rotation p50 %.3f deg p95 %.3f deg\n",
                  percentile(r.singleShotTranslation, 0.5) * 1e3, percentile(r.singleShotTranslation, 0.95) * 1e3,
                  percentile(r.singleShotRotation, 0.5) * deg, percentile(r.singleShotRotation, 0.95) * deg);
      std::printf("  after centermodel: translation p50 %.3f mm p95 %.3f mm max %.3f mm, rotation p50 %.3f deg p95 %.3f deg max %.3f deg\n",
                  percentile(r.translationError, 0.5) * 1e3, percentile(r.translationError, 0.95) * 1e3,
                  percentile(r.translationError, 1.0) * 1e3, percentile(r.rotationError, 0.5) * deg,
                  percentile(r.rotationError, 0.95) * deg, percentile(r.rotationError, 1.0) * deg);
      for (const auto& f : r.failures) {
        std::printf("  FAILED %s\n", f.c_str());
      }
    }
  }
  return blobs > 0 ? 0 : 1;
}
