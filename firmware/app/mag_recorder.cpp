#include "firmware/app/mag_recorder.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace firmware {

hal::Status RecordingMagnetometer::read(hal::MagSample& out) noexcept {
  const hal::Status s = inner_.read(out);
  if (s == hal::Status::kOk && out.valid) {
    if (records_.size() < records_.capacity()) {
      records_.push_back(MagRecord{out.timestamp_ns, out.field_ut});
    } else {
      ++dropped_;
    }
  }
  return s;
}

void write_mag_csv(const std::string& path, const std::vector<MagRecord>& records) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream o(path);
  if (!o) throw std::runtime_error("cannot write " + path);
  o << "t_s,mx_ut,my_ut,mz_ut\n";
  const int64_t t0 = records.empty() ? 0 : records.front().timestamp_ns;
  char buf[128];
  for (const MagRecord& r : records) {
    std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,%.4f\n", static_cast<double>(r.timestamp_ns - t0) * 1e-9,
                  r.field_ut[0], r.field_ut[1], r.field_ut[2]);
    o << buf;
  }
  if (!o.flush()) throw std::runtime_error("cannot write " + path);
}

}  // namespace firmware
