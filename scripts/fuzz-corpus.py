#!/usr/bin/env python3
"""Seed corpora of the fuzz targets (tests/fuzz), made from the repository's data.

Usage: fuzz-corpus.py SOURCE_DIR OUT_DIR [STRNAV]

Writes OUT_DIR/<target>/seed-* for every target. Large files are cut to a few KB
(a valid prefix: a header and its first records) so the fuzzers mutate small inputs.
With STRNAV (the CLI), a short simulated drive is recorded as the bag seed (and, with
the rosbag tool, copies of it with bz2 and with lz4 chunks).
"""
import bz2
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile

SMALL = 4096  # bytes of a text seed cut from a larger file


def head_lines(path, limit=SMALL):
    """The first lines of a text file, at most `limit` bytes, cut at a line end."""
    data = path.read_bytes()[:limit]
    return data[: data.rfind(b"\n") + 1] if b"\n" in data else data


def with_count(header_lines, key, count):
    return [f"{key} {count}" if ln.startswith(key + " ") else ln for ln in header_lines]


def pcd_seeds(data):
    seeds = {}
    for name in ("bun4.pcd", "bunny.pcd"):
        seeds[name] = (data / "pointclouds/pcl" / name).read_bytes()
    # Binary and binary_compressed copies of the first points of a fast_gicp cloud.
    raw = (data / "pointclouds/fast_gicp/251370668.pcd").read_bytes()
    at = raw.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = raw[:at].decode().splitlines()
    n = 64
    points = raw[at : at + n * 16]
    header = with_count(with_count(header, "WIDTH", n), "POINTS", n)
    seeds["binary.pcd"] = ("\n".join(header) + "\n").encode() + points
    # binary_compressed: the fields one after another, LZF-coded as literal runs.
    columns = b"".join(
        b"".join(points[i * 16 + f * 4 : i * 16 + f * 4 + 4] for i in range(n)) for f in range(4)
    )
    lzf = b"".join(
        bytes([len(columns[k : k + 32]) - 1]) + columns[k : k + 32]
        for k in range(0, len(columns), 32)
    )
    header[-1] = "DATA binary_compressed"
    seeds["compressed.pcd"] = (
        ("\n".join(header) + "\n").encode() + struct.pack("<II", len(lzf), len(columns)) + lzf
    )
    return seeds


def vtk_seed(data):
    lines = (data / "pointclouds/libpointmatcher/cloud.00000.vtk").read_text().splitlines()
    n = 50
    at = next(i for i, ln in enumerate(lines) if ln.startswith("POINTS "))
    out = lines[:at] + [f"POINTS {n} float"] + lines[at + 1 : at + 1 + n]
    out += [f"VERTICES {n} {2 * n}"] + [f"1 {i}" for i in range(n)]
    return ("\n".join(out) + "\n").encode()


def ros_map_seeds(data):
    seeds = {}
    for yaml in sorted((data / "ros_maps").glob("*.yaml")) + [data / "maps/demo.yaml"]:
        text = yaml.read_text()
        image = next(ln.split(":", 1)[1].strip().strip("\"'") for ln in text.splitlines()
                     if ln.startswith("image:"))
        image_path = yaml.parent / image
        if image_path.stat().st_size > 64 * 1024:
            continue  # a map too large to mutate quickly
        ext = image_path.suffix
        text = "\n".join("image: map" + ext if ln.startswith("image:") else ln
                         for ln in text.splitlines())
        seeds[yaml.stem + ext] = text.encode() + b"\n#IMAGE\n" + image_path.read_bytes()
        pgm = image_path.with_suffix(".pgm")
        if ext == ".png" and pgm.exists():  # the same map as a PGM
            text = text.replace("image: map.png", "image: map.pgm")
            seeds[yaml.stem + ".pgm"] = text.encode() + b"\n#IMAGE\n" + pgm.read_bytes()
    # Small images of every Netpbm kind the decoder reads (plain and raw PBM, PGM and
    # PPM, a grey + alpha PAM), as map.pgm: the decoder goes by the content.
    header = ("image: map.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
              "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n#IMAGE\n")
    netpbm = {
        ".pbm": [b"P1\n4 2\n1 0 0 1\n0 1 1 0\n", b"P4\n4 2\n\x90\x60"],
        ".pgm": [b"P2\n# plain\n3 2\n15\n0 7 15\n15 7 0\n"],
        ".ppm": [b"P3\n2 1\n255\n0 0 0 254 205 100\n",
                 b"P6\n2 1\n255\n" + bytes([0, 0, 0, 254, 205, 100])],
        ".pam": [b"P7\nWIDTH 2\nHEIGHT 1\nDEPTH 2\nMAXVAL 255\nTUPLTYPE GRAYSCALE_ALPHA\n"
                 b"ENDHDR\n" + bytes([0, 255, 254, 0])],
    }
    for ext, images in netpbm.items():
        for k, image in enumerate(images):
            seeds[f"netpbm{k}{ext}"] = header.encode() + image
    return seeds


def movingai_seeds(data, suffix):
    seeds = {}
    for path in sorted((data / "movingai").glob("*" + suffix)):
        if suffix == ".map":
            seeds[path.name] = path.read_bytes() if path.stat().st_size < 80000 else None
        else:
            seeds[path.name] = head_lines(path)
    return {k: v for k, v in seeds.items() if v is not None}


def journal_seed():
    rows = []
    for i in range(3):
        rows.append(
            '{"index":%d,"unit":[0.5,0.25],"values":[1.5,%d],"params":{"q":1.5,"horizon":%d},'
            '"seed":%d,"objective":0.%d5,"failed":false,"wall_s":1.25,'
            '"detail":{"train_rmse_m":0.1,"steer_rate_rms_rad_s":0.2,"failed_runs":0,"runs":6}}'
            % (i, 10 + i, 10 + i, 7 + i, i)
        )
    return ("\n".join(rows) + "\n").encode()


def reference_seed():
    lines = ["t,x,y,yaw,v,omega"]
    for k in range(20):
        lines.append(f"{0.1 * k:.1f},{0.1 * k:.2f},0,0,1,0")
    return ("\n".join(lines) + "\n").encode()


def euroc_seed():
    lines = ["#timestamp [ns], p_x [m], p_y [m], p_z [m], q_w [], q_x [], q_y [], q_z []"]
    for k in range(10):
        lines.append(f"{1403636579758555392 + k * 5000000},{0.01 * k},0.2,0.3,1,0,0,0")
    return ("\n".join(lines) + "\n").encode()


def tum_seed(data):
    poses = head_lines(data / "kitti_poses/00.txt", 2048).decode().splitlines()
    out = []
    for k, line in enumerate(poses):
        m = [float(v) for v in line.split()]
        out.append(f"{0.1 * k:.1f} {m[3]} {m[7]} {m[11]} 0 0 0 1")
    return ("\n".join(out) + "\n").encode()


def cloud_points(data, n=64):
    """The first n points of PCL's bunny (x, y, z) as floats."""
    lines = (data / "pointclouds/pcl/bunny.pcd").read_text().splitlines()
    at = lines.index("DATA ascii") + 1
    return [tuple(float(v) for v in ln.split()) for ln in lines[at : at + n]]


def ply_seeds(data):
    """The bunny's first points as PLY: ascii, and binary little-endian with intensity."""
    pts = cloud_points(data)
    head = ["ply", "format {}", "element vertex %d" % len(pts), "property float x",
            "property float y", "property float z"]
    ascii_ply = "\n".join(head).format("ascii 1.0") + "\nend_header\n"
    ascii_ply += "".join("%g %g %g\n" % p for p in pts)
    binary = ("\n".join(head + ["property float intensity"]).format("binary_little_endian 1.0")
              + "\nend_header\n").encode()
    binary += b"".join(struct.pack("<4f", *p, 0.5) for p in pts)
    return {"ascii.ply": ascii_ply.encode(), "binary.ply": binary}


def kitti_bin_seed(data):
    """The bunny's first points as a KITTI .bin (x, y, z, intensity as float32)."""
    return b"".join(struct.pack("<4f", *p, 0.25) for p in cloud_points(data))


def bag_seeds(strnav):
    """The drive as recorded (uncompressed chunks) and, with the rosbag tool, the same bag
    with bz2 and with lz4 chunks (so the fuzzer starts inside compressed chunks too)."""
    with tempfile.TemporaryDirectory() as tmp:
        bag = pathlib.Path(tmp) / "drive.bag"
        subprocess.run(
            [strnav, "sim", "--scenario", str(SOURCE / "data/scenarios/box_room.yaml"),
             "--duration", "0.2", "--out", tmp, "--record", str(bag)],
            check=True, stdout=subprocess.DEVNULL)
        seeds = {"drive.bag": bag.read_bytes()}
        if shutil.which("rosbag"):
            for kind in ("bz2", "lz4"):
                packed = pathlib.Path(tmp) / f"drive_{kind}.bag"
                shutil.copy(bag, packed)
                subprocess.run(["rosbag", "compress", f"--{kind}", "-q", str(packed)],
                               check=True, stdout=subprocess.DEVNULL)
                seeds[packed.name] = packed.read_bytes()
        return seeds


def main():
    global SOURCE
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    SOURCE = pathlib.Path(sys.argv[1]).resolve()
    out = pathlib.Path(sys.argv[2])
    data = SOURCE / "data"
    configs = data / "configs"
    clf_head = head_lines_bz2(data / "slam2d/intel.clf.bz2")
    corpora = {
        "ros_map": ros_map_seeds(data),
        "movingai_map": movingai_seeds(data, ".map"),
        "movingai_scen": movingai_seeds(data, ".scen"),
        "carmen": {"intel.clf": clf_head},
        "carmen_bz2": {"intel.clf.bz2": bz2.compress(clf_head)},
        "relations": {p.name: head_lines(p) for p in (data / "slam2d").glob("*.relations")},
        "pcd": pcd_seeds(data),
        "vtk": {"cloud.vtk": vtk_seed(data)},
        "ply": ply_seeds(data),
        "cloud_csv": {p.name: head_lines(p) for p in (data / "pointclouds/libpointmatcher").glob("*.csv")},
        "kitti_bin": {"cloud.bin": kitti_bin_seed(data)},
        "tum": {"poses.tum": tum_seed(data)},
        "euroc": {"data.csv": euroc_seed()},
        "kitti": {p.name: head_lines(p, 2048) for p in [data / "kitti_poses/00.txt"]},
        "kitti_times": {"times.txt": head_lines(data / "kitti_poses/00_times.txt", 1024)},
        "mat": {"aa3_gpsx.mat": (data / "odom_imu/victoria_park/aa3_gpsx.mat").read_bytes()},
        "reference_csv": {"reference.csv": reference_seed()},
        "scenario_yaml": {p.name: p.read_bytes() for p in (data / "scenarios").glob("*.yaml")},
        "vehicle_yaml": {"vehicle.yaml": (configs / "vehicle.yaml").read_bytes()},
        "controller_yaml": dict(
            [("tracking_realistic.yaml", (configs / "tracking_realistic.yaml").read_bytes())]
            + [(p.parent.name + ".yaml", p.read_bytes()) for p in configs.glob("tuned/*/best.yaml")]
        ),
        "profile_yaml": {p.name: p.read_bytes() for p in configs.glob("profile_*.yaml")},
        "ekf_yaml": {"ekf.yaml": (configs / "ekf_robot_localization_bag1.yaml").read_bytes()},
        "lio_yaml": {"lio.yaml": (configs / "lio_wheel.yaml").read_bytes()},
        "tune_space_yaml": {"tune_space.yaml": (configs / "tune_space.yaml").read_bytes()},
        "navigator_yaml": {"navigator.yaml": b"speed_mps: 0.8\nmargin_m: 0.3\npose_source: localizer\n"
                           b"vehicle:\n  wheelbase_m: 0.65\n  control_rate_hz: 30\n"},
        "tune_journal": {"evaluations.jsonl": journal_seed()},
    }
    if len(sys.argv) == 4:
        corpora["bag"] = bag_seeds(sys.argv[3])
    for target, seeds in corpora.items():
        folder = out / target
        folder.mkdir(parents=True, exist_ok=True)
        for name, content in seeds.items():
            (folder / ("seed-" + name)).write_bytes(content)
    print(f"fuzz-corpus: {sum(len(s) for s in corpora.values())} seeds for "
          f"{len(corpora)} targets in {out}")


def head_lines_bz2(path):
    with bz2.open(path, "rb") as f:
        data = f.read(SMALL)
    return data[: data.rfind(b"\n") + 1]


if __name__ == "__main__":
    main()
