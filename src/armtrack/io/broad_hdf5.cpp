#include "armtrack/io/broad_hdf5.hpp"

#include <hdf5.h>

#include <cmath>
#include <fstream>

#include "armtrack/core/error.hpp"

namespace armtrack::io {
namespace {

/// Closes an HDF5 handle when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Silences libhdf5's own error stack printing for the lifetime of the object.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

struct Matrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> values;  // row-major
};

Matrix read_dataset(hid_t file, const std::string& path_str, const std::string& name, int want_cols,
                    bool required) {
  Matrix m;
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) {
    if (!required) return m;
    throw InputError(path_str + ": missing dataset '" + name + "'");
  }
  Handle ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw InputError(path_str + ": cannot open dataset '" + name + "'");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 1};
  if (rank < 1 || rank > 2)
    throw InputError(path_str + ": dataset '" + name + "' has rank " + std::to_string(rank));
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  m.rows = dims[0];
  m.cols = rank == 2 ? dims[1] : 1;
  if (int(m.cols) != want_cols) {
    throw InputError(path_str + ": dataset '" + name + "' has " + std::to_string(m.cols) +
                     " columns, expected " + std::to_string(want_cols));
  }
  m.values.resize(m.rows * m.cols);
  Handle ftype(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(ftype.get());
  herr_t st;
  if (cls == H5T_ENUM || (cls == H5T_INTEGER && H5Tget_size(ftype.get()) == 1)) {
    // Booleans (h5py stores them as an 8-bit enum): read the raw bytes.
    std::vector<unsigned char> raw(m.values.size());
    Handle mtype(H5Tget_native_type(ftype.get(), H5T_DIR_ASCEND), H5Tclose);
    if (H5Tget_size(mtype.get()) != 1)
      throw InputError(path_str + ": dataset '" + name + "' has an unsupported type");
    st = H5Dread(ds.get(), mtype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    for (std::size_t i = 0; i < raw.size(); ++i) m.values[i] = raw[i] ? 1.0 : 0.0;
  } else if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
    st = H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.values.data());
  } else {
    throw InputError(path_str + ": dataset '" + name + "' is not numeric");
  }
  if (st < 0) throw InputError(path_str + ": cannot read dataset '" + name + "'");
  return m;
}

double read_rate(hid_t file, const std::string& path_str) {
  if (H5Aexists(file, "sampling_rate") <= 0) {
    // Some exports store it as a scalar dataset instead.
    if (H5Lexists(file, "sampling_rate", H5P_DEFAULT) > 0) {
      Handle ds(H5Dopen2(file, "sampling_rate", H5P_DEFAULT), H5Dclose);
      double v = 0;
      if (ds.ok() && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) >= 0)
        return v;
    }
    throw InputError(path_str + ": missing attribute 'sampling_rate'");
  }
  Handle attr(H5Aopen(file, "sampling_rate", H5P_DEFAULT), H5Aclose);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw InputError(path_str + ": attribute 'sampling_rate' is not a scalar");
  }
  double v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) {
    throw InputError(path_str + ": cannot read attribute 'sampling_rate'");
  }
  return v;
}

std::vector<Vec3> to_vec3(const Matrix& m) {
  std::vector<Vec3> out(m.rows);
  for (std::size_t i = 0; i < m.rows; ++i)
    out[i] = Vec3(m.values[3 * i], m.values[3 * i + 1], m.values[3 * i + 2]);
  return out;
}

void check_finite(const std::vector<Vec3>& v, const std::string& path_str, const char* name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].allFinite()) {
      throw InputError(path_str + ": dataset '" + name + "' row " + std::to_string(i) +
                       ": non-finite value");
    }
  }
}

}  // namespace

bool is_hdf5(const std::filesystem::path& path) {
  // HDF5 needs a seekable file; a FIFO or device must not lose its first bytes to this check.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

BroadTrial read_broad_hdf5(const std::filesystem::path& path) {
  const std::string p = path.string();
  if (!std::filesystem::exists(path)) throw InputError(p + ": no such file");
  QuietHdf5 quiet;
  Handle file(H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError(p + ": not an HDF5 file or cannot be opened");

  BroadTrial t;
  t.name = path.stem().string();
  t.rate_hz = read_rate(file.get(), p);
  if (!(t.rate_hz > 0) || !std::isfinite(t.rate_hz)) {
    throw InputError(p + ": attribute 'sampling_rate' is not a positive number");
  }
  t.gyr = to_vec3(read_dataset(file.get(), p, "imu_gyr", 3, true));
  t.acc = to_vec3(read_dataset(file.get(), p, "imu_acc", 3, true));
  const Matrix mag = read_dataset(file.get(), p, "imu_mag", 3, false);
  t.mag = to_vec3(mag);
  const Matrix quat = read_dataset(file.get(), p, "opt_quat", 4, false);
  const Matrix pos = read_dataset(file.get(), p, "opt_pos", 3, false);
  const Matrix mov = read_dataset(file.get(), p, "movement", 1, false);

  const std::size_t n = t.gyr.size();
  auto check_len = [&](std::size_t rows, const char* name) {
    if (rows != 0 && rows != n) {
      throw InputError(p + ": dataset '" + name + "' has " + std::to_string(rows) +
                       " rows, 'imu_gyr' has " + std::to_string(n));
    }
  };
  check_len(t.acc.size(), "imu_acc");
  if (t.acc.size() != n) throw InputError(p + ": dataset 'imu_acc' is empty");
  check_len(mag.rows, "imu_mag");
  check_len(quat.rows, "opt_quat");
  check_len(pos.rows, "opt_pos");
  check_len(mov.rows, "movement");
  check_finite(t.gyr, p, "imu_gyr");
  check_finite(t.acc, p, "imu_acc");
  check_finite(t.mag, p, "imu_mag");

  t.opt_quat.resize(quat.rows);
  for (std::size_t i = 0; i < quat.rows; ++i) {
    const double* q = &quat.values[4 * i];
    t.opt_quat[i] = Quat(q[0], q[1], q[2], q[3]);
  }
  t.opt_pos = to_vec3(pos);
  t.movement.resize(mov.rows);
  for (std::size_t i = 0; i < mov.rows; ++i) t.movement[i] = mov.values[i] != 0.0;
  return t;
}

ImuRecording broad_to_imu(const BroadTrial& trial) {
  ImuRecording rec;
  rec.rate_hz = trial.rate_hz;
  rec.has_mag = trial.mag.size() == trial.size();
  rec.samples.resize(trial.size());
  for (std::size_t i = 0; i < trial.size(); ++i) {
    ImuSample& s = rec.samples[i];
    s.counter = static_cast<std::uint32_t>(i);
    s.t = double(i) / trial.rate_hz;
    s.gyr = trial.gyr[i];
    s.acc = trial.acc[i];
    if (rec.has_mag) s.mag = trial.mag[i];
  }
  return rec;
}

}  // namespace armtrack::io
