// OpenVDB peer of dsr for bench/run.py (section `peers`): the same volume,
// iso-surface and view rendered with OpenVDB's level-set ray tracer.
//
// Built by the harness (bench/dsrbench/openvdb.py):
//   g++ -O3 -DNDEBUG -std=c++17 vdb_bench.cpp -o vdb_bench -lopenvdb -ltbb -lImath
//
// Input: a raw float32 little-endian volume, x fastest (the harness converts
// the scene's volume), its dims, uniform spacing, origin and the isovalue.
// Sample (i, j, k) sits at world origin + (i, j, k) * spacing, as in dsr.
//
// 1. A FloatGrid holds the samples (index space = sample indices, transform
//    = spacing and origin); `tools::levelSetRebuild(grid, iso)` meshes the
//    iso-surface at `iso` (VolumeToMesh) and rebuilds a narrow-band signed
//    distance field from it (MeshToVolume, sign by flood fill: negative
//    inside, i.e. where the value is above iso, as dsr's inside). Its zero
//    crossing is the surface dsr renders, up to the meshing and the SDF's
//    voxel resolution.
// 2. `tools::LevelSetRayIntersector` over the camera the harness computed
//    from the dsr scene: pixel (px, py), row 0 at the top, goes along
//    normalize(forward + u * right + v * up) with u = 2 (px + 0.5) / W - 1,
//    v = 1 - 2 (py + 0.5) / H, where `right` and `up` already carry
//    tan(fov / 2) (and the aspect ratio for `right`): dsr's pinhole camera
//    (crates/dsr/src/scene/camera.rs), computed by dsrbench.openvdb.
//    tbb::parallel_for over rows in a tbb::task_arena of --threads threads,
//    one intersector copy per range (the class is not thread-safe).
//    Shading: the colour times (ambient + diffuse * max(0, n . l)) for the one
//    point light, the background elsewhere, written as sRGB 8-bit PPM.
// 3. The render is repeated --runs times; JSON on stdout: times (read, grid,
//    rebuild, intersector set-up, every render and their median), hits and
//    coverage (hits / rays).
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/RayIntersector.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using openvdb::Vec3R;

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

[[noreturn]] void die(const std::string& msg) {
    std::cerr << "vdb_bench: " << msg << "\n";
    std::exit(2);
}

// --key v1 v2 ... : every option takes a fixed number of values.
struct Args {
    std::map<std::string, std::vector<std::string>> kv;
    const std::vector<std::string>& get(const std::string& k, size_t n) const {
        auto it = kv.find(k);
        if (it == kv.end()) die("missing --" + k);
        if (it->second.size() != n) die("--" + k + " takes " + std::to_string(n) + " value(s)");
        return it->second;
    }
    double num(const std::string& k) const { return std::stod(get(k, 1)[0]); }
    Vec3R vec(const std::string& k) const {
        const auto& v = get(k, 3);
        return Vec3R(std::stod(v[0]), std::stod(v[1]), std::stod(v[2]));
    }
    std::string str(const std::string& k) const { return get(k, 1)[0]; }
    bool has(const std::string& k) const { return kv.count(k) != 0; }
};

Args parse(int argc, char** argv) {
    Args a;
    std::string key;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) == 0) {
            key = s.substr(2);
            a.kv[key];
        } else if (key.empty()) {
            die("value before any option: " + s);
        } else {
            a.kv[key].push_back(s);
        }
    }
    return a;
}

unsigned char srgb8(double c) {
    c = std::min(std::max(c, 0.0), 1.0);
    double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return static_cast<unsigned char>(std::lround(s * 255.0));
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    Args a = parse(argc, argv);
    const std::string volume = a.str("volume");
    const auto& d = a.get("dims", 3);
    const int nx = std::stoi(d[0]), ny = std::stoi(d[1]), nz = std::stoi(d[2]);
    const double spacing = a.num("spacing");
    const Vec3R origin = a.vec("origin");
    const float iso = static_cast<float>(a.num("iso"));
    const Vec3R eye = a.vec("eye"), fwd = a.vec("forward"), right = a.vec("right"), up = a.vec("up");
    const auto& sz = a.get("size", 2);
    const int W = std::stoi(sz[0]), H = std::stoi(sz[1]);
    const int threads = std::stoi(a.str("threads"));
    const int runs = std::stoi(a.str("runs"));
    const Vec3R light = a.vec("light"), color = a.vec("color"), bg = a.vec("background");
    const double ambient = a.num("ambient"), diffuse = a.num("diffuse");
    const double half_width = a.has("half-width") ? a.num("half-width") : openvdb::LEVEL_SET_HALF_WIDTH;
    const std::string out = a.has("out") ? a.str("out") : "";
    if (nx < 2 || ny < 2 || nz < 2 || W < 1 || H < 1 || threads < 1 || runs < 1 || !(spacing > 0)) die("bad dims, size, threads, runs or spacing");

    openvdb::initialize();
    tbb::task_arena arena(threads);

    // Read the float32 samples (x fastest).
    double t0 = now();
    const size_t n = size_t(nx) * ny * nz;
    std::vector<float> samples(n);
    {
        std::ifstream f(volume, std::ios::binary);
        if (!f) die("cannot open " + volume);
        f.read(reinterpret_cast<char*>(samples.data()), std::streamsize(n * sizeof(float)));
        if (size_t(f.gcount()) != n * sizeof(float)) die(volume + ": expected " + std::to_string(n * sizeof(float)) + " bytes");
    }
    double t_read = now() - t0;

    // The dense samples as a FloatGrid; outside the box the background (the
    // smallest sample, below iso for any surface that is there) closes the
    // surface as the box's faces close dsr's.
    t0 = now();
    float lo = *std::min_element(samples.begin(), samples.end());
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(lo);
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(spacing);
    xform->postTranslate(origin);
    grid->setTransform(xform);
    {
        auto acc = grid->getAccessor();
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    float v = samples[size_t(i) + size_t(nx) * (size_t(j) + size_t(ny) * k)];
                    if (v != lo) acc.setValue(openvdb::Coord(i, j, k), v);
                }
    }
    double t_grid = now() - t0;

    t0 = now();
    openvdb::FloatGrid::Ptr ls;
    arena.execute([&] { ls = openvdb::tools::levelSetRebuild(*grid, iso, float(half_width)); });
    double t_rebuild = now() - t0;
    if (!ls || ls->activeVoxelCount() == 0) die("levelSetRebuild gave an empty level set (no surface at this isovalue?)");

    t0 = now();
    openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid> proto(*ls);
    double t_setup = now() - t0;

    std::vector<unsigned char> img(size_t(W) * H * 3);
    const unsigned char bg8[3] = {srgb8(bg[0]), srgb8(bg[1]), srgb8(bg[2])};
    std::vector<double> times;
    long long hits = 0;
    for (int r = 0; r < runs; ++r) {
        std::atomic<long long> count{0};
        double t = now();
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
                auto inter = proto;  // one intersector per range: it is not thread-safe
                long long local = 0;
                Vec3R xyz, normal;
                for (int py = rows.begin(); py != rows.end(); ++py) {
                    const double v = 1.0 - 2.0 * (py + 0.5) / H;
                    unsigned char* row = &img[size_t(py) * W * 3];
                    for (int px = 0; px < W; ++px) {
                        const double u = 2.0 * (px + 0.5) / W - 1.0;
                        Vec3R dir = fwd + right * u + up * v;
                        dir.normalize();
                        openvdb::math::Ray<double> ray(eye, dir);
                        unsigned char* p = row + 3 * px;
                        if (inter.intersectsWS(ray, xyz, normal)) {
                            ++local;
                            Vec3R nn = normal;
                            nn.normalize();
                            Vec3R l = light - xyz;
                            l.normalize();
                            const double k = ambient + diffuse * std::max(0.0, nn.dot(l));
                            for (int c = 0; c < 3; ++c) p[c] = srgb8(color[c] * k);
                        } else {
                            p[0] = bg8[0];
                            p[1] = bg8[1];
                            p[2] = bg8[2];
                        }
                    }
                }
                count += local;
            });
        });
        times.push_back(now() - t);
        hits = count.load();
    }

    if (!out.empty()) {
        std::ofstream f(out, std::ios::binary);
        f << "P6\n" << W << " " << H << "\n255\n";
        f.write(reinterpret_cast<const char*>(img.data()), std::streamsize(img.size()));
        if (!f) die("cannot write " + out);
    }

    std::ostringstream js;
    js.precision(9);
    js << "{\"openvdb_version\": \"" << openvdb::getLibraryVersionString() << "\", \"threads\": " << threads
       << ", \"width\": " << W << ", \"height\": " << H << ", \"read_s\": " << t_read << ", \"grid_s\": " << t_grid
       << ", \"rebuild_s\": " << t_rebuild << ", \"setup_s\": " << t_setup
       << ", \"build_s\": " << (t_grid + t_rebuild + t_setup) << ", \"render_s\": " << median(times)
       << ", \"render_runs_s\": [";
    for (size_t i = 0; i < times.size(); ++i) js << (i ? ", " : "") << times[i];
    js << "], \"hits\": " << hits << ", \"primary_rays\": " << (long long)W * H
       << ", \"coverage\": " << double(hits) / (double(W) * H) << ", \"level_set_active_voxels\": " << ls->activeVoxelCount()
       << ", \"half_width\": " << half_width << ", \"voxel_size\": " << spacing << "}";
    std::cout << js.str() << std::endl;
    return 0;
}
