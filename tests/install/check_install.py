#!/usr/bin/env python3
"""The installed package, used as a user would use it (issue #28).

  install   `cmake --install` into a temporary prefix; checks the layout, the systemd unit's
            paths, pkg-config's answer; builds tests/install/consumer (find_package(modalfold
            CONFIG), modalfold::client) against that prefix only, links its object again
            with pkg-config's flags alone, starts the installed modalfoldd on loopback and
            runs both consumers against it (CreateSession + ComputeModes, checked in
            consumer.cpp).
  deb       cpack into a temporary folder; checks both .debs with dpkg-deb -I / -c.

Exit 0 when everything holds; else 1, every problem on stderr.
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
from loopback_daemon import LoopbackDaemon  # noqa: E402

BUILD_SECONDS = 300  # the consumer compiles protobuf headers; slow on a loaded 2-core machine
RUN_SECONDS = 60


class Problems:
    def __init__(self):
        self.items = []

    def expect(self, condition, what):
        if not condition:
            self.items.append(what)
        return condition


def run(argv, problems, what, timeout=BUILD_SECONDS, env=None):
    """stdout of `argv`, or None (a problem noted) when it fails."""
    try:
        result = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, env=env)
    except (OSError, subprocess.TimeoutExpired) as error:
        problems.expect(False, f"{what}: {error}")
        return None
    if not problems.expect(result.returncode == 0,
                           f"{what}: exit {result.returncode}\n{result.stdout}{result.stderr}"):
        return None
    return result.stdout


def one(pattern):
    found = glob.glob(pattern)
    return Path(found[0]) if len(found) == 1 else None


def check_layout(prefix, problems):
    for relative in ("bin/modalfoldd", "bin/modalfold", "include/modalfold/client/client.h",
                     "include/modalfold/client/rpc_status.h",
                     "include/modalfold/core/common/status.h",
                     "include/modalfold/modalfold/v1/service.pb.h",
                     "include/modalfold/modalfold/v1/service.grpc.pb.h",
                     "include/modalfold/modalfold/v1/scene.pb.h",
                     "share/modalfold/proto/modalfold/v1/service.proto",
                     "lib/systemd/system/modalfoldd.service", "etc/default/modalfoldd"):
        problems.expect((prefix / relative).is_file(), f"not installed: {relative}")
    problems.expect(one(f"{prefix}/lib*/**/cmake/modalfold/modalfoldConfig.cmake") is not None
                    or one(f"{prefix}/lib*/cmake/modalfold/modalfoldConfig.cmake") is not None,
                    "not installed: modalfoldConfig.cmake")
    unit = prefix / "lib/systemd/system/modalfoldd.service"
    if unit.is_file():
        text = unit.read_text()
        problems.expect(re.search(rf"^ExecStart={re.escape(str(prefix))}/bin/modalfoldd ", text, re.M),
                        f"the installed unit's ExecStart is not {prefix}/bin/modalfoldd")
        problems.expect(f"EnvironmentFile=-{prefix}/etc/default/modalfoldd" in text,
                        "the installed unit does not read the installed settings file")


def check_pkg_config(prefix, problems):
    """pkg-config's flags for modalfold, checked against the installed files; None if it fails."""
    pc = one(f"{prefix}/lib*/pkgconfig/modalfold.pc") or one(f"{prefix}/lib*/*/pkgconfig/modalfold.pc")
    if not problems.expect(pc is not None, "not installed: modalfold.pc"):
        return None
    env = dict(os.environ, PKG_CONFIG_PATH=str(pc.parent))
    flags = run(["pkg-config", "--cflags", "--libs", "modalfold"], problems, "pkg-config modalfold",
                env=env)
    if flags is None:
        return None
    words = flags.split()
    includes = [w[2:] for w in words if w.startswith("-I")]
    libdirs = [w[2:] for w in words if w.startswith("-L")]
    problems.expect(any(Path(d, "client/client.h").is_file() for d in includes),
                    f"pkg-config's -I does not hold client/client.h: {flags.strip()}")
    problems.expect(any(Path(d, "libmodalfold_client.a").is_file() for d in libdirs),
                    f"pkg-config's -L does not hold libmodalfold_client.a: {flags.strip()}")
    problems.expect("-lmodalfold_client" in words and "-lgrpc++" in words,
                    f"pkg-config's libraries lack the client or grpc++: {flags.strip()}")
    return words


def check_install(args, problems):
    with tempfile.TemporaryDirectory(prefix="modalfold-install-") as scratch_name:
        scratch = Path(scratch_name)
        prefix = scratch / "prefix"
        if run(["cmake", "--install", args.build_dir, "--prefix", str(prefix)], problems,
               "cmake --install") is None:
            return
        check_layout(prefix, problems)
        pkg_config_flags = check_pkg_config(prefix, problems)

        consumer_build = scratch / "consumer"
        configure = ["cmake", "-S", args.consumer, "-B", str(consumer_build), "-G", "Ninja",
                     "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}"]
        if args.cxx_compiler:
            configure.append(f"-DCMAKE_CXX_COMPILER={args.cxx_compiler}")
        if args.launcher:
            configure.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={args.launcher}")
        if run(configure, problems, "configure the consumer") is None:
            return
        if run(["cmake", "--build", str(consumer_build)], problems, "build the consumer") is None:
            return
        consumers = [consumer_build / "consumer"]
        # The same object linked by pkg-config's library list alone: for static libraries the
        # list must be complete and in order, which only a link shows.
        if pkg_config_flags is not None:
            linked = consumer_build / "consumer_by_pkg_config"
            objects = glob.glob(f"{consumer_build}/**/consumer.cpp.o", recursive=True)
            if problems.expect(len(objects) == 1, f"consumer objects: {objects}") and run(
                    [args.cxx_compiler or "c++", objects[0], "-o", str(linked), *pkg_config_flags],
                    problems, "link the consumer with pkg-config's flags") is not None:
                consumers.append(linked)

        problems.expect(run([str(prefix / "bin/modalfold"), "--help"], problems,
                            "the installed CLI", timeout=RUN_SECONDS) is not None,
                        "the installed modalfold does not run")
        try:
            with LoopbackDaemon(prefix / "bin/modalfoldd", scratch) as daemon:
                for consumer in consumers:
                    output = run([str(consumer), daemon.address], problems,
                                 f"{consumer.name} against the installed modalfoldd", timeout=RUN_SECONDS)
                    if output is not None:
                        print(f"{consumer.name}: {output}", end="")
        except RuntimeError as error:
            problems.expect(False, str(error))


def deb_field(info, name):
    match = re.search(rf"^ {name}: (.*)$", info, re.M)
    return match.group(1) if match else ""


def check_deb(args, problems):
    with tempfile.TemporaryDirectory(prefix="modalfold-deb-") as scratch_name:
        scratch = Path(scratch_name)
        if run(["cpack", "--config", str(Path(args.build_dir) / "CPackConfig.cmake"), "-B",
                str(scratch)], problems, "cpack") is None:
            return
        runtime = one(f"{scratch}/modalfold_*.deb")
        development = one(f"{scratch}/modalfold-dev_*.deb")
        if not problems.expect(runtime and development, f"cpack made {os.listdir(scratch)}"):
            return

        info = run(["dpkg-deb", "-I", str(runtime)], problems, "dpkg-deb -I modalfold") or ""
        runtime_depends = deb_field(info, "Depends")
        for library in ("libgrpc++", "libprotobuf", "libcholmod", "libopenblas", "libc6"):
            problems.expect(library in runtime_depends,
                            f"modalfold Depends lacks {library}: {runtime_depends}")
        files = run(["dpkg-deb", "-c", str(runtime)], problems, "dpkg-deb -c modalfold") or ""
        for path in ("./usr/bin/modalfoldd", "./usr/bin/modalfold",
                     "./usr/lib/systemd/system/modalfoldd.service", "./etc/default/modalfoldd"):
            problems.expect(re.search(rf" {re.escape(path)}$", files, re.M), f"modalfold lacks {path}")
        unit = run(["sh", "-c", f"dpkg-deb --fsys-tarfile '{runtime}' | tar -xO ./usr/lib/systemd/system/modalfoldd.service"],
                   problems, "the packaged unit") or ""
        problems.expect(re.search(r"^ExecStart=/usr/bin/modalfoldd ", unit, re.M),
                        "the packaged unit does not start /usr/bin/modalfoldd")
        problems.expect("EnvironmentFile=-/etc/default/modalfoldd" in unit,
                        "the packaged unit does not read /etc/default/modalfoldd")
        conffiles = run(["sh", "-c", f"dpkg-deb --ctrl-tarfile '{runtime}' | tar -xO ./conffiles"],
                        problems, "the packaged conffiles") or ""
        problems.expect("/etc/default/modalfoldd" in conffiles.split(), "settings file not a conffile")

        info = run(["dpkg-deb", "-I", str(development)], problems, "dpkg-deb -I modalfold-dev") or ""
        depends = deb_field(info, "Depends")
        for package in ("libgrpc++-dev", "libprotobuf-dev", "protobuf-compiler-grpc"):
            problems.expect(package in depends, f"modalfold-dev Depends lacks {package}: {depends}")
        files = run(["dpkg-deb", "-c", str(development)], problems, "dpkg-deb -c modalfold-dev") or ""
        for pattern in (r"/usr/include/modalfold/client/client\.h", r"/usr/lib/.*libmodalfold_client\.a",
                        r"/usr/lib/.*cmake/modalfold/modalfoldConfig\.cmake",
                        r"/usr/lib/.*pkgconfig/modalfold\.pc"):
            problems.expect(re.search(pattern, files), f"modalfold-dev lacks {pattern}")
        print(f"{runtime.name}: Depends: {runtime_depends}")
        print(f"{development.name}: Depends: {depends}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("check", choices=("install", "deb"))
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--consumer", help="source of tests/install/consumer")
    parser.add_argument("--cxx-compiler", help="the build's C++ compiler, for the consumer")
    parser.add_argument("--launcher", help="the build's compiler launcher (ccache), if any")
    args = parser.parse_args()
    problems = Problems()
    (check_install if args.check == "install" else check_deb)(args, problems)
    for problem in problems.items:
        print(f"check_install {args.check}: {problem}", file=sys.stderr)
    return 1 if problems.items else 0


if __name__ == "__main__":
    sys.exit(main())
