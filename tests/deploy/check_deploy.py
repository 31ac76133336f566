#!/usr/bin/env python3
"""Checks that deploy/ agrees with CI, with itself and with the daemon it deploys.

Subcommands (each one CTest test, see tests/deploy/CMakeLists.txt):
  dockerfile-matches-ci  the image is built by the same scripts as CI
  manifests              every YAML parses; ports, flags and names agree
  envoy-session-key      Envoy hashes on the client's session metadata key
  daemon-flags           the daemon starts, serves health and stops on SIGTERM
                         with the ConfigMap's and the systemd unit's flags
  secrets                no manifest holds a literal secret; deploy/make-secrets.sh
                         makes the token and a CA-signed certificate the setups use

Needs python3 with python3-yaml (both from deploy/install-deps.sh), nothing else.
Exit status 0 when every check holds, 1 with one line per problem otherwise.
"""

import argparse
import base64
import json
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:
    import yaml
except ImportError:
    sys.exit("check_deploy: python3-yaml is missing (deploy/install-deps.sh installs it)")

PORT = 50051
# --health-listen: health alone, plaintext, no token, for probes and Envoy's health checks.
HEALTH_PORT = 50052
SESSION_KEY = "x-modalfold-session"
DATA_DIR = "/var/lib/modalfold"

# The daemon's flags, from the service contract; each takes one value.
DAEMON_FLAGS = {
    "listen": re.compile(r"^\S+:\d+$"),
    "health-listen": re.compile(r"^\S+:\d+$"),
    "data-dir": re.compile(r"^/\S*$"),
    "workers": re.compile(r"^[1-9]\d*$"),
    "max-sessions": re.compile(r"^[1-9]\d*$"),
    "max-vertices": re.compile(r"^[1-9]\d*$"),
    "max-queued-jobs": re.compile(r"^[1-9]\d*$"),
    "max-memory": re.compile(r"^[1-9]\d*(K|M|G|T|KiB|MiB|GiB|TiB)?$"),
    "session-ttl": re.compile(r"^\d+(h|m|s)$"),
    "tls-cert": re.compile(r"^\S+$"),
    "tls-key": re.compile(r"^\S+$"),
    "auth-token-file": re.compile(r"^\S+$"),
    "auth-tokens": re.compile(r"^\S+$"),
    "max-sessions-per-tenant": re.compile(r"^\d+$"),
    "max-queued-jobs-per-tenant": re.compile(r"^\d+$"),
    "max-computations-per-tenant": re.compile(r"^\d+$"),
    "max-jobs-per-tenant": re.compile(r"^\d+$"),
    "job-ttl": re.compile(r"^\d+(h|m|s)$"),
    "log-level": re.compile(r"^(info|debug|warn|error)$"),
}
# The daemon's files that hold secrets: each must come from a secret mount.
SECRET_FLAGS = ("auth-token-file", "tls-cert", "tls-key")
# Where every shipped setup mounts the files of deploy/make-secrets.sh.
SECRETS_DIR = "/run/secrets/modalfold"
SECRET_FILES = ("token", "tls.crt", "tls.key", "ca.crt", "ca.key")


class Problems:
    """Collects every failed expectation so that one run reports all of them."""

    def __init__(self):
        self.items = []

    def add(self, where, message):
        self.items.append(f"{where}: {message}")

    def expect(self, condition, where, message):
        if not condition:
            self.add(where, message)
        return condition


class Repo:
    """Paths of the files the checks read, relative to the repository root."""

    def __init__(self, root):
        self.root = Path(os.path.abspath(root))
        self.deploy = self.root / "deploy"
        self.dockerfile = self.deploy / "Dockerfile"
        self.build_script = self.deploy / "build.sh"
        self.ci_run = self.root / ".ci" / "run"
        self.compose = self.deploy / "compose.yaml"
        self.k8s = self.deploy / "k8s"
        self.root_kustomization = self.deploy / "kustomization.yaml"
        self.make_secrets = self.deploy / "make-secrets.sh"
        self.envoy = self.deploy / "envoy" / "envoy.yaml"
        self.unit = self.deploy / "modalfoldd.service"
        self.session_header = self.root / "server" / "ids.h"

    def rel(self, path):
        """`path` as written relative to the root (symlinks are not followed)."""
        return os.path.relpath(os.path.abspath(path), self.root)


# --------------------------------------------------------------------------------
# Parsers


def read_text(path, problems, what, where=None):
    try:
        return Path(path).read_text()
    except FileNotFoundError:
        problems.add(where or str(path), f"missing ({what})")
    return None


def shell_commands(text):
    """Simple commands of a shell script, each as a list of words.

    Joins backslash continuations and splits at ; & | && || and newlines. Enough for
    the straight-line scripts of CI and RUN steps; it does not evaluate anything.
    """
    commands = []
    for line in text.replace("\\\n", " ").splitlines():
        lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|()")
        lexer.whitespace_split = True
        lexer.commenters = "#"
        current = []
        try:
            words = list(lexer)
        except ValueError:  # unbalanced quotes: fall back to whitespace words
            words = line.split("#", 1)[0].split()
        for word in words:
            if word and set(word) <= set(";&|()"):
                if current:
                    commands.append(current)
                current = []
            else:
                current.append(word)
        if current:
            commands.append(current)
    return commands


RUNNERS = {"bash", "sh", "exec", "time", "env", "source", ".", "sudo", "command"}


def script_calls(commands, script):
    """Indices of the commands that run `script` (e.g. deploy/build.sh) and their args."""
    calls = []
    for index, words in enumerate(commands):
        position = 0
        while position < len(words) and (words[position] in RUNNERS or words[position].startswith("-")
                                         or re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[position])):
            position += 1
        if position < len(words) and words[position].endswith(script):
            target = words[position]
            prefix = target[: -len(script)]
            # "deploy/build.sh", "./deploy/build.sh", "$repo/deploy/build.sh" all count.
            if prefix in ("", "./") or prefix.endswith("/"):
                calls.append((index, words[position + 1:]))
    return calls


def dockerfile_instructions(text):
    """(stage, instruction, arguments) for each instruction of a Dockerfile.

    stage is the 0-based index of the FROM it belongs to. Handles backslash
    continuations and comment lines inside them, as the Dockerfile syntax does.
    """
    instructions = []
    logical = ""
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith("#") or (not line and not logical):
            continue
        if line.endswith("\\"):
            logical += line[:-1] + " "
            continue
        logical += line
        if logical.strip():
            keyword, _, arguments = logical.strip().partition(" ")
            instructions.append([keyword.upper(), arguments.strip()])
        logical = ""
    stage = -1
    result = []
    for keyword, arguments in instructions:
        if keyword == "FROM":
            stage += 1
        result.append((stage, keyword, arguments))
    return result


def exec_form(arguments):
    """The word list of a JSON exec form (["a", "b"]), or None for shell form."""
    if arguments.startswith("["):
        try:
            words = json.loads(arguments)
            if isinstance(words, list) and all(isinstance(w, str) for w in words):
                return words
        except json.JSONDecodeError:
            pass
    return None


def parse_flags(words, where, problems):
    """[(flag, value)] from "--flag value" / "--flag=value" words; reports strays."""
    flags = []
    position = 0
    while position < len(words):
        word = words[position]
        if not word.startswith("--"):
            problems.add(where, f"unexpected argument {word!r} (every daemon flag takes --NAME VALUE)")
            position += 1
            continue
        name, eq, value = word[2:].partition("=")
        if not eq:
            if position + 1 >= len(words):
                problems.add(where, f"--{name} has no value")
                break
            value = words[position + 1]
            position += 1
        flags.append((name, value))
        position += 1
    return flags


def check_flags(flags, where, problems):
    """Every flag is a daemon flag, given once, with a well-formed value."""
    seen = set()
    for name, value in flags:
        rule = DAEMON_FLAGS.get(name)
        if not problems.expect(rule is not None, where,
                               f"--{name} is not a modalfoldd flag (known: {', '.join(sorted(DAEMON_FLAGS))})"):
            continue
        problems.expect(name not in seen, where, f"--{name} given twice")
        seen.add(name)
        problems.expect(bool(rule.match(value)), where, f"--{name} {value!r} is not a valid value")


def listen_port(flags, flag="listen"):
    for name, value in flags:
        if name == flag:
            host, _, port = value.rpartition(":")
            return host, int(port) if port.isdigit() else None
    return None, None


def systemd_directives(text):
    """{section: [(key, value)]} of a unit file, continuations joined."""
    sections = {}
    current = None
    logical = ""
    for raw in text.splitlines():
        line = raw.strip()
        if not logical and (not line or line[0] in "#;"):
            continue
        if line.endswith("\\"):
            logical += line[:-1] + " "
            continue
        logical += line
        if logical.startswith("[") and logical.endswith("]"):
            current = logical[1:-1]
            sections.setdefault(current, [])
        elif "=" in logical and current is not None:
            key, _, value = logical.partition("=")
            sections[current].append((key.strip(), value.strip()))
        logical = ""
    return sections


def unit_exec_start(repo, problems):
    """(argv, directives of [Service]) of the systemd unit's ExecStart."""
    text = read_text(repo.unit, problems, "the systemd unit")
    if text is None:
        return None, {}
    service = dict(systemd_directives(text).get("Service", []))
    exec_start = service.get("ExecStart")
    if not problems.expect(bool(exec_start), repo.rel(repo.unit), "no ExecStart= in [Service]"):
        return None, service
    argv = shlex.split(exec_start.lstrip("-@:+!"))
    # A bare $NAME word is systemd's expansion of a variable from EnvironmentFile= (site flags,
    # deploy/modalfoldd.default): it must be defined there, and adds no flag by default.
    settings = repo.deploy / "modalfoldd.default"
    defined = set(re.findall(r"^([A-Z_]+)=", settings.read_text(), re.M)) if settings.exists() else set()
    for word in argv:
        name = re.fullmatch(r"\$([A-Z_]+)", word)
        if name:
            problems.expect(name.group(1) in defined, repo.rel(repo.unit),
                            f"ExecStart uses ${name.group(1)}, which {repo.rel(settings)} does not define")
    argv = [word for word in argv if not re.fullmatch(r"\$[A-Z_]+", word)]
    return argv, service


_parsed = {}


def load_yaml_documents(path, problems, where):
    """The non-empty documents of a YAML file; a file that fails is reported once."""
    key = (Path(path).resolve(), id(problems))
    if key not in _parsed:
        try:
            _parsed[key] = [d for d in yaml.safe_load_all(Path(path).read_text()) if d is not None]
        except FileNotFoundError:
            problems.add(where, "missing")
            _parsed[key] = []
        except yaml.YAMLError as error:
            problems.add(where, f"does not parse: {error}")
            _parsed[key] = []
    return _parsed[key]


# --------------------------------------------------------------------------------
# (a) dockerfile-matches-ci


def build_dir_after_deps(commands, where, problems, missing):
    """The tree deploy/build.sh builds in `commands` when deploy/install-deps.sh runs first,
    else None (and the problem is recorded; `missing` formats the name of a script not called)."""
    deps = script_calls(commands, "deploy/install-deps.sh")
    build = script_calls(commands, "deploy/build.sh")
    problems.expect(bool(deps), where, missing.format("deploy/install-deps.sh"))
    problems.expect(bool(build), where, missing.format("deploy/build.sh"))
    if not (deps and build):
        return None
    problems.expect(deps[0][0] < build[0][0], where,
                    "deploy/install-deps.sh must run before deploy/build.sh")
    return build[0][1][0] if build[0][1] else "build"


def check_dockerfile_matches_ci(repo):
    problems = Problems()
    where_df = repo.rel(repo.dockerfile)

    text = read_text(repo.dockerfile, problems, "the container image")
    build_dir_image = None
    if text is not None:
        instructions = dockerfile_instructions(text)
        froms = [a for s, k, a in instructions if k == "FROM"]
        problems.expect(len(froms) >= 2, where_df, "expected a builder and a runtime stage")
        if froms:
            problems.expect(froms[0].split()[0] == "debian:bookworm", where_df,
                            f"builder stage must be FROM debian:bookworm, is {froms[0]!r}")
            problems.expect(froms[-1].split()[0] == "debian:bookworm-slim", where_df,
                            f"runtime stage must be FROM debian:bookworm-slim, is {froms[-1]!r}")
        builder_runs = shell_commands("\n".join(a for s, k, a in instructions if k == "RUN" and s == 0))
        build_dir_image = build_dir_after_deps(builder_runs, where_df, problems,
                                               "no RUN step of the builder stage calls {}")
        if build_dir_image is not None:
            # The runtime stage must copy the binaries out of that build tree.
            copies = " ".join(a for s, k, a in instructions if k == "COPY" and s > 0 and "--from=" in a)
            for binary in ("server/modalfoldd", "client/modalfold"):
                problems.expect(f"{build_dir_image.rstrip('/')}/{binary}" in copies, where_df,
                                f"runtime stage does not COPY --from the builder's {build_dir_image}/{binary}")

    where_bs = repo.rel(repo.build_script)
    text = read_text(repo.build_script, problems, "the one build entry point")
    if text is not None:
        commands = shell_commands(text)
        configure = [c for c in commands if c[:1] == ["cmake"] and "-S" in c]
        if problems.expect(len(configure) == 1, where_bs, "expected exactly one `cmake -S ...` configure"):
            words = configure[0]
            joined = " ".join(words)
            for option in ("-DCMAKE_BUILD_TYPE=Release", "-DMODALFOLD_WERROR=ON"):
                problems.expect(option in words, where_bs, f"configure lacks {option}")
            problems.expect("-G Ninja" in joined, where_bs, "configure lacks -G Ninja")
        problems.expect(any(c[:2] == ["cmake", "--build"] for c in commands), where_bs,
                        "no `cmake --build` step")

    where_ci = ".ci/run"
    if not repo.ci_run.is_file():
        problems.add(where_ci, "missing: CI must build through deploy/install-deps.sh and "
                               "deploy/build.sh like deploy/Dockerfile does (the lead writes .ci/run)")
    else:
        commands = shell_commands(repo.ci_run.read_text())
        build_dir_ci = build_dir_after_deps(commands, where_ci, problems,
                                            "does not call {} (the Dockerfile does)")
        if build_dir_ci is not None:
            for words in commands:
                if words[:1] == ["ctest"] and "--test-dir" in words[:-1]:
                    test_dir = words[words.index("--test-dir") + 1]
                    problems.expect(test_dir.rstrip("/") == build_dir_ci.rstrip("/"), where_ci,
                                    f"ctest --test-dir {test_dir} is not the tree deploy/build.sh "
                                    f"built ({build_dir_ci})")
    return problems


# --------------------------------------------------------------------------------
# (b) manifests


def k8s_documents(repo, problems):
    """{kind: [document]} of every YAML file under deploy/k8s."""
    by_kind = {}
    for path in sorted(repo.k8s.glob("*.yaml")):
        for document in load_yaml_documents(path, problems, repo.rel(path)):
            if isinstance(document, dict) and "kind" in document:
                document["__file__"] = repo.rel(path)
                by_kind.setdefault(document["kind"], []).append(document)
    return by_kind


def k8s_one(by_kind, kind, problems, name=None):
    items = [d for d in by_kind.get(kind, []) if name is None or d["metadata"]["name"] == name]
    if not problems.expect(len(items) == 1, "deploy/k8s", f"expected one {kind}{' ' + name if name else ''}, "
                           f"found {len(items)}"):
        return None
    return items[0]


def statefulset_container(statefulset):
    containers = statefulset["spec"]["template"]["spec"]["containers"]
    return next((c for c in containers if c["name"] == "modalfoldd"), containers[0])


def configmap_flags(configmap):
    """[(flag, value)] of the flags ConfigMap, in its order."""
    return [(str(k), str(v)) for k, v in (configmap.get("data") or {}).items()]


def check_statefulset_args(statefulset, configmap, problems):
    """The container's args are exactly "--KEY $(ENV)" per ConfigMap key."""
    where = statefulset["__file__"]
    container = statefulset_container(statefulset)
    env_to_key = {}
    for env in container.get("env", []):
        ref = (env.get("valueFrom") or {}).get("configMapKeyRef")
        if ref:
            problems.expect(ref.get("name") == configmap["metadata"]["name"], where,
                            f"env {env['name']} reads ConfigMap {ref.get('name')!r}, "
                            f"not {configmap['metadata']['name']!r}")
            env_to_key[env["name"]] = ref.get("key")
    args = parse_flags([str(a) for a in container.get("args", [])], where + " args", problems)
    keys = [k for k, _ in configmap_flags(configmap)]
    for flag, value in args:
        match = re.fullmatch(r"\$\((\w+)\)", value)
        if not problems.expect(match is not None, where, f"arg --{flag} {value!r} does not come from the ConfigMap"):
            continue
        problems.expect(env_to_key.get(match.group(1)) == flag, where,
                        f"--{flag} reads $({match.group(1)}), which is ConfigMap key "
                        f"{env_to_key.get(match.group(1))!r}, not {flag!r}")
    problems.expect(sorted(f for f, _ in args) == sorted(keys), where,
                    f"args flags {sorted(f for f, _ in args)} differ from ConfigMap keys {sorted(keys)}")


def check_statefulset(statefulset, configmap, by_kind, problems):
    where = statefulset["__file__"]
    spec = statefulset["spec"]
    pod = spec["template"]["spec"]
    container = statefulset_container(statefulset)
    flags = dict(configmap_flags(configmap))

    ports = [p.get("containerPort") for p in container.get("ports", [])]
    problems.expect(ports == [PORT, HEALTH_PORT], where, f"container ports {ports}, expected [{PORT}, {HEALTH_PORT}]")
    mounts = {m["mountPath"]: m["name"] for m in container.get("volumeMounts", [])}
    for probe in ("startupProbe", "livenessProbe", "readinessProbe"):
        # The health port: health alone, plaintext, no token (the main port wants one).
        command = [str(w) for w in ((container.get(probe) or {}).get("exec") or {}).get("command", [])]
        if problems.expect(command[:2] == ["modalfold", "health"], where,
                           f"{probe} must exec `modalfold health`"):
            joined = " ".join(command)
            problems.expect(f"--server 127.0.0.1:{HEALTH_PORT}" in joined, where,
                            f"{probe} must probe the health port 127.0.0.1:{HEALTH_PORT}")
            problems.expect("--tls-ca" not in command, where, f"{probe}: the health port is plaintext")
            problems.expect("--token-file" not in command, where, f"{probe}: the health port needs no token")

    pod_security = pod.get("securityContext", {})
    container_security = container.get("securityContext", {})
    problems.expect(pod_security.get("runAsNonRoot") is True, where, "pod securityContext lacks runAsNonRoot: true")
    problems.expect(pod_security.get("runAsUser") == 10001, where, "pod must run as uid 10001 (the image's user)")
    problems.expect(container_security.get("readOnlyRootFilesystem") is True, where,
                    "container lacks readOnlyRootFilesystem: true")
    problems.expect(container_security.get("allowPrivilegeEscalation") is False, where,
                    "container lacks allowPrivilegeEscalation: false")
    resources = container.get("resources", {})
    for part in ("requests", "limits"):
        for resource in ("cpu", "memory"):
            problems.expect(resource in resources.get(part, {}), where, f"resources.{part}.{resource} missing")

    claims = [c["metadata"]["name"] for c in spec.get("volumeClaimTemplates", [])]
    data_dir = flags.get("data-dir")
    problems.expect(mounts.get(data_dir) in claims, where,
                    f"--data-dir {data_dir} is not a mount of a volumeClaimTemplate ({claims})")
    generated = generated_secret_keys(by_kind.get("__root_kustomization__"))
    for flag in SECRET_FLAGS:
        path = flags.get(flag)
        if not problems.expect(bool(path), where, f"--{flag} missing: the daemons run with TLS and a token"):
            continue
        directory, _, key = path.rpartition("/")
        volume = next((v for v in pod.get("volumes", []) if v["name"] == mounts.get(directory)), None)
        names = volume_secret_names(volume)
        if problems.expect(bool(names), where, f"--{flag} {path}: {directory} is not a Secret volume mount"):
            problems.expect(any(key in generated.get(name, ()) for name in names), where,
                            f"--{flag} {path}: no Secret of {names} generated by deploy/kustomization.yaml "
                            f"has key {key!r}")


def volume_secret_names(volume):
    """Names of the Secrets a volume mounts (a secret volume, or a projected one)."""
    if not volume:
        return []
    if "secret" in volume:
        return [volume["secret"].get("secretName")]
    return [(source.get("secret") or {}).get("name")
            for source in (volume.get("projected") or {}).get("sources", []) if "secret" in source]


def generated_secret_keys(kustomization):
    """{Secret name: [keys]} of a kustomization's secretGenerator (files: KEY=PATH or PATH)."""
    keys = {}
    for generator in (kustomization or {}).get("secretGenerator", []):
        keys[generator.get("name")] = [f.split("=")[0] if "=" in f else f.rpartition("/")[2]
                                       for f in generator.get("files", [])]
    return keys


def pod_ports(by_kind, selector, extra_workloads):
    """{port name or number: containerPort} of the pods a Service selects."""
    ports = {}
    for workload in by_kind.get("StatefulSet", []) + by_kind.get("Deployment", []) + extra_workloads:
        labels = workload["spec"]["template"]["metadata"].get("labels", {})
        if selector and all(labels.get(k) == v for k, v in selector.items()):
            for container in workload["spec"]["template"]["spec"]["containers"]:
                for port in container.get("ports", []):
                    ports[port["containerPort"]] = port["containerPort"]
                    if "name" in port:
                        ports[port["name"]] = port["containerPort"]
    return ports


def check_services(by_kind, statefulset, envoy_workloads, problems):
    services = by_kind.get("Service", [])
    names = {s["metadata"]["name"]: s for s in services}
    headless = names.get(statefulset["spec"]["serviceName"])
    if problems.expect(headless is not None, statefulset["__file__"],
                       f"serviceName {statefulset['spec']['serviceName']!r} is no Service in deploy/k8s"):
        problems.expect(headless["spec"].get("clusterIP") == "None", headless["__file__"],
                        f"{headless['metadata']['name']} must be headless (clusterIP: None)")
    problems.expect(any(s["spec"].get("clusterIP") != "None" for s in services), "deploy/k8s",
                    "no client-facing (non-headless) Service")
    for service in services:
        where = f"{service['__file__']} Service {service['metadata']['name']}"
        selected = pod_ports(by_kind, service["spec"].get("selector"), envoy_workloads)
        problems.expect(bool(selected), where, "selects no pods of deploy/k8s or deploy/envoy")
        for port in service["spec"].get("ports", []):
            problems.expect(port.get("port") == PORT, where, f"port {port.get('port')}, expected {PORT}")
            target = port.get("targetPort", port.get("port"))
            problems.expect(selected.get(target) == PORT, where,
                            f"targetPort {target!r} is not container port {PORT} of the selected pods")


def check_kustomization(directory, repo, problems):
    path = directory / "kustomization.yaml"
    documents = load_yaml_documents(path, problems, repo.rel(path))
    if not documents:
        return {}
    kustomization = documents[0]
    for resource in kustomization.get("resources", []):
        target = directory / resource
        problems.expect(target.is_file() or (target / "kustomization.yaml").is_file(), repo.rel(path),
                        f"resource {resource!r} is neither a file nor a kustomization directory")
    for generator in kustomization.get("configMapGenerator", []):
        for file in generator.get("files", []):
            problems.expect((directory / file.split("=")[-1]).is_file(), repo.rel(path),
                            f"configMapGenerator file {file!r} missing")
    return kustomization


def check_root_kustomization(repo, problems):
    """deploy/kustomization.yaml: the k8s folder plus Secrets generated from git-ignored files."""
    where = repo.rel(repo.root_kustomization)
    documents = load_yaml_documents(repo.root_kustomization, problems, where)
    if not documents:
        return {}
    kustomization = documents[0]
    problems.expect("k8s" in kustomization.get("resources", []), where, "must include the k8s folder")
    for generator in kustomization.get("secretGenerator", []):
        for file in generator.get("files", []):
            path = file.split("=")[-1]
            problems.expect(path.startswith("secrets/"), where,
                            f"secretGenerator file {path!r} must come from secrets/ (deploy/make-secrets.sh)")
        problems.expect(not generator.get("literals"), where,
                        f"secretGenerator {generator.get('name')!r} must not hold literals")
    return kustomization


def envoy_config(repo, problems):
    documents = load_yaml_documents(repo.envoy, problems, repo.rel(repo.envoy))
    return documents[0] if documents else None


def envoy_cluster(config, problems, where):
    clusters = config.get("static_resources", {}).get("clusters", [])
    if problems.expect(len(clusters) == 1, where, f"expected one cluster, found {len(clusters)}"):
        return clusters[0]
    return None


def envoy_endpoints(cluster):
    return [e["endpoint"]["address"]["socket_address"]
            for group in cluster["load_assignment"]["endpoints"] for e in group["lb_endpoints"]]


def check_envoy(repo, statefulset, namespace, problems):
    where = repo.rel(repo.envoy)
    config = envoy_config(repo, problems)
    if config is None:
        return
    listeners = config.get("static_resources", {}).get("listeners", [])
    ports = [l["address"]["socket_address"]["port_value"] for l in listeners]
    problems.expect(ports == [PORT], where, f"listener ports {ports}, expected [{PORT}]")
    for listener in listeners:
        for chain in listener.get("filter_chains", []):
            tls = ((chain.get("transport_socket") or {}).get("typed_config") or {}).get("@type", "")
            problems.expect(tls.endswith("DownstreamTlsContext"), where,
                            "every listener filter chain must terminate TLS (DownstreamTlsContext)")
    cluster = envoy_cluster(config, problems, where)
    if cluster is None:
        return
    problems.expect(cluster.get("lb_policy") == "RING_HASH", where, "cluster lb_policy must be RING_HASH")
    http = (cluster.get("typed_extension_protocol_options", {})
            .get("envoy.extensions.upstreams.http.v3.HttpProtocolOptions", {}))
    problems.expect("http2_protocol_options" in http.get("explicit_http_config", {}), where,
                    "upstream is not explicitly HTTP/2 (gRPC needs it)")
    upstream = (cluster.get("transport_socket") or {}).get("typed_config") or {}
    problems.expect(upstream.get("@type", "").endswith("UpstreamTlsContext") and
                    "trusted_ca" in (upstream.get("common_tls_context") or {}).get("validation_context", {}),
                    where, "the cluster must speak TLS to the daemons and verify them (trusted_ca)")
    checks = cluster.get("health_checks", [])
    problems.expect(any("grpc_health_check" in c for c in checks), where, "no gRPC health check")
    # Health checks go to the health port, plaintext: the main port wants a token Envoy lacks.
    plaintext = [m.get("match") for m in cluster.get("transport_socket_matches", [])
                 if (m.get("transport_socket") or {}).get("name") == "envoy.transport_sockets.raw_buffer"]
    for health_check in checks:
        problems.expect(health_check.get("transport_socket_match_criteria") in plaintext, where,
                        "health checks must select a plaintext (raw_buffer) transport_socket_matches entry")
    endpoints = envoy_endpoints(cluster)
    for endpoint in endpoints:
        problems.expect(endpoint.get("port_value") == PORT, where,
                        f"endpoint {endpoint.get('address')} port {endpoint.get('port_value')}, expected {PORT}")
    health_ports = [(e["endpoint"].get("health_check_config") or {}).get("port_value")
                    for group in cluster["load_assignment"]["endpoints"] for e in group["lb_endpoints"]]
    problems.expect(health_ports == [HEALTH_PORT] * len(endpoints), where,
                    f"endpoints' health_check_config ports {health_ports}, expected {HEALTH_PORT} each")
    if statefulset is not None:
        name = statefulset["metadata"]["name"]
        expected = [f"{name}-{i}.{statefulset['spec']['serviceName']}.{namespace}.svc.cluster.local"
                    for i in range(statefulset["spec"].get("replicas", 1))]
        actual = [e.get("address") for e in endpoints]
        problems.expect(actual == expected, where,
                        f"endpoints {actual} are not the StatefulSet's {len(expected)} pods {expected}")


def check_dockerfile_runtime(repo, problems):
    where = repo.rel(repo.dockerfile)
    text = read_text(repo.dockerfile, problems, "the container image")
    if text is None:
        return
    last = max((s for s, _, _ in dockerfile_instructions(text)), default=0)
    runtime = [(k, a) for s, k, a in dockerfile_instructions(text) if s == last]
    exposed = [p for k, a in runtime if k == "EXPOSE" for p in a.split()]
    problems.expect(exposed == [str(PORT)], where, f"EXPOSE {exposed}, expected [{PORT}]")
    problems.expect(("USER", "10001:10001") in runtime, where, "runtime stage must run as USER 10001:10001")
    volumes = [a.strip('[]" ') for k, a in runtime if k == "VOLUME"]
    problems.expect(volumes == [DATA_DIR], where, f"VOLUME {volumes}, expected [{DATA_DIR}]")
    health = [a for k, a in runtime if k == "HEALTHCHECK"]
    if problems.expect(len(health) == 1, where, "expected one HEALTHCHECK"):
        problems.expect(f"127.0.0.1:{HEALTH_PORT}" in health[0] and "health" in health[0], where,
                        f"HEALTHCHECK must run `modalfold health --server 127.0.0.1:{HEALTH_PORT}` "
                        "(the health port: no token)")
    entrypoint = [exec_form(a) for k, a in runtime if k == "ENTRYPOINT"]
    if problems.expect(len(entrypoint) == 1 and entrypoint[0], where, "expected one exec-form ENTRYPOINT"):
        argv = entrypoint[0]
        problems.expect(argv[0].endswith("modalfoldd"), where, f"ENTRYPOINT runs {argv[0]!r}, not modalfoldd")
        flags = parse_flags(argv[1:], where + " ENTRYPOINT", problems)
        check_flags(flags, where + " ENTRYPOINT", problems)
        problems.expect(listen_port(flags) == ("0.0.0.0", PORT), where,
                        f"ENTRYPOINT must --listen 0.0.0.0:{PORT}, has {listen_port(flags)}")
        problems.expect(listen_port(flags, "health-listen") == ("127.0.0.1", HEALTH_PORT), where,
                        f"ENTRYPOINT must --health-listen 127.0.0.1:{HEALTH_PORT} (for HEALTHCHECK, "
                        f"inside the container), has {listen_port(flags, 'health-listen')}")
        problems.expect(("data-dir", DATA_DIR) in flags, where, f"ENTRYPOINT must set --data-dir {DATA_DIR}")
        for flag in SECRET_FLAGS:
            problems.expect(dict(flags).get(flag, "").startswith(SECRETS_DIR + "/"), where,
                            f"ENTRYPOINT must set --{flag} to a file of {SECRETS_DIR}: TLS and a token by default")


def check_compose(repo, entrypoint_flags, problems):
    where = repo.rel(repo.compose)
    documents = load_yaml_documents(repo.compose, problems, where)
    if not documents:
        return
    compose = documents[0]
    services = compose.get("services", {})
    service = services.get("modalfoldd")
    if not problems.expect(service is not None, where, "no service modalfoldd"):
        return
    build = service.get("build", {})
    problems.expect(build.get("dockerfile") == "deploy/Dockerfile" and
                    os.path.normpath(repo.compose.parent / build.get("context", ".")) == str(repo.root), where,
                    "build must be deploy/Dockerfile with the repository root as context")
    flags = parse_flags([str(w) for w in service.get("command", [])], where + " command", problems)
    check_flags(entrypoint_flags + flags, where + " ENTRYPOINT+command", problems)
    published = [str(p).rsplit(":", 1)[-1] for p in service.get("ports", [])]
    problems.expect(published == [str(PORT)], where, f"published container ports {published}, expected [{PORT}]")
    test = " ".join(str(w) for w in (service.get("healthcheck") or {}).get("test", []))
    problems.expect(f"--server 127.0.0.1:{HEALTH_PORT}" in test, where,
                    f"healthcheck must probe the health port 127.0.0.1:{HEALTH_PORT}")
    problems.expect(listen_port(entrypoint_flags + flags, "health-listen")[1] == HEALTH_PORT, where,
                    f"--health-listen must be on port {HEALTH_PORT} for the healthcheck")
    volumes = [str(v).split(":") for v in service.get("volumes", [])]
    problems.expect(any(v[-1] == DATA_DIR and v[0] in (compose.get("volumes") or {}) for v in volumes), where,
                    f"{DATA_DIR} is not a named volume declared under volumes:")
    # Where each mounted secret lands in the container (short syntax: /run/secrets/NAME).
    targets = {}
    for entry in service.get("secrets", []):
        source = entry if isinstance(entry, str) else entry.get("source")
        target = f"/run/secrets/{source}" if isinstance(entry, str) else entry.get("target", f"/run/secrets/{source}")
        problems.expect(source in (compose.get("secrets") or {}), where, f"secret {source!r} is not declared")
        targets[target] = source
    effective = dict(entrypoint_flags + flags)
    for flag in SECRET_FLAGS:
        path = effective.get(flag, "")
        problems.expect(path in targets, where,
                        f"--{flag} {path!r} is not a mounted compose secret (TLS and a token by default)")
    problems.expect("--tls-ca" not in test and "--token-file" not in test, where,
                    "healthcheck: the health port is plaintext and needs no token")


def check_unit(repo, problems):
    where = repo.rel(repo.unit)
    argv, service = unit_exec_start(repo, problems)
    if argv is None:
        return
    flags = parse_flags(argv[1:], where + " ExecStart", problems)
    check_flags(flags, where + " ExecStart", problems)
    problems.expect(listen_port(flags)[1] == PORT, where, f"ExecStart must listen on port {PORT}")
    state = service.get("StateDirectory")
    problems.expect(state is not None and ("data-dir", f"/var/lib/{state}") in flags, where,
                    f"--data-dir must be /var/lib/<StateDirectory> (StateDirectory={state})")
    for key, expected in (("KillSignal", "SIGTERM"), ("Restart", "on-failure"), ("NoNewPrivileges", "yes"),
                          ("ProtectSystem", "strict"), ("ProtectHome", "yes"), ("PrivateTmp", "yes")):
        problems.expect(service.get(key) == expected, where, f"{key}={service.get(key)}, expected {expected}")
    problems.expect("TimeoutStopSec" in service, where, "no TimeoutStopSec=")


def check_manifests(repo):
    problems = Problems()
    for path in sorted(repo.deploy.rglob("*.y*ml")):
        load_yaml_documents(path, problems, repo.rel(path))

    by_kind = k8s_documents(repo, problems)
    by_kind["__root_kustomization__"] = check_root_kustomization(repo, problems)
    kustomization = check_kustomization(repo.k8s, repo, problems)
    check_kustomization(repo.envoy.parent, repo, problems)
    namespace = kustomization.get("namespace", "default")
    envoy_workloads = []
    for path in sorted(repo.envoy.parent.glob("*.yaml")):
        if path != repo.envoy and path.name != "kustomization.yaml":
            envoy_workloads += [d for d in load_yaml_documents(path, problems, repo.rel(path))
                                if isinstance(d, dict) and d.get("kind") in ("Deployment", "StatefulSet")]
    for workload in envoy_workloads:
        for container in workload["spec"]["template"]["spec"]["containers"]:
            ports = [p.get("containerPort") for p in container.get("ports", [])]
            problems.expect(ports == [PORT], "deploy/envoy", f"{container['name']} ports {ports}, expected [{PORT}]")

    configmap = k8s_one(by_kind, "ConfigMap", problems)
    statefulset = k8s_one(by_kind, "StatefulSet", problems)
    if configmap is not None:
        where = configmap["__file__"]
        flags = configmap_flags(configmap)
        check_flags(flags, where, problems)
        problems.expect(listen_port(flags) == ("0.0.0.0", PORT), where, f"listen must be 0.0.0.0:{PORT}")
        problems.expect(listen_port(flags, "health-listen") == ("0.0.0.0", HEALTH_PORT), where,
                        f"health-listen must be 0.0.0.0:{HEALTH_PORT} (Envoy's health checks reach it)")
        problems.expect(dict(flags).get("data-dir") == DATA_DIR, where, f"data-dir must be {DATA_DIR}")
    if statefulset is not None and configmap is not None:
        check_statefulset_args(statefulset, configmap, problems)
        check_statefulset(statefulset, configmap, by_kind, problems)
    if statefulset is not None:
        check_services(by_kind, statefulset, envoy_workloads, problems)

    check_envoy(repo, statefulset, namespace, problems)
    check_dockerfile_runtime(repo, problems)
    entrypoint = []
    if repo.dockerfile.is_file():
        found = [exec_form(a) for _, k, a in dockerfile_instructions(repo.dockerfile.read_text()) if k == "ENTRYPOINT"]
        if found and found[-1]:
            entrypoint = parse_flags(found[-1][1:], "Dockerfile ENTRYPOINT", Problems())
    check_compose(repo, entrypoint, problems)
    check_unit(repo, problems)
    return problems


# --------------------------------------------------------------------------------
# (c) envoy-session-key


def check_envoy_session_key(repo):
    problems = Problems()
    where = repo.rel(repo.envoy)
    config = envoy_config(repo, problems)
    if config is not None:
        headers = []
        for listener in config.get("static_resources", {}).get("listeners", []):
            for chain in listener.get("filter_chains", []):
                for network_filter in chain.get("filters", []):
                    route_config = network_filter.get("typed_config", {}).get("route_config", {})
                    for host in route_config.get("virtual_hosts", []):
                        for route in host.get("routes", []):
                            for policy in route.get("route", {}).get("hash_policy", []):
                                headers.append((policy.get("header") or {}).get("header_name"))
        problems.expect(headers == [SESSION_KEY], where,
                        f"routes hash on {headers}, expected exactly [{SESSION_KEY!r}]")
        cluster = envoy_cluster(config, problems, where)
        if cluster is not None:
            problems.expect(cluster.get("lb_policy") == "RING_HASH", where,
                            "a hash_policy only pins sessions with lb_policy RING_HASH")

    where = repo.rel(repo.session_header)
    text = read_text(repo.session_header, problems,
                     f'the kSessionMetadataKey of client and server, expected = "{SESSION_KEY}"', where)
    if text is not None:
        keys = re.findall(r'kSessionMetadataKey\s*(?:\[\s*\])?\s*=\s*"([^"]*)"', text)
        problems.expect(keys == [SESSION_KEY], where,
                        f"kSessionMetadataKey is {keys}, expected [{SESSION_KEY!r}] as Envoy hashes on it")
    return problems


# --------------------------------------------------------------------------------
# (d) daemon-flags


def free_loopback_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def make_secrets(repo, directory):
    """Runs deploy/make-secrets.sh into `directory`; raises RuntimeError when it fails."""
    result = subprocess.run(["bash", str(repo.make_secrets), str(directory)], stdin=subprocess.DEVNULL,
                            capture_output=True, text=True, timeout=120)
    if result.returncode != 0:
        raise RuntimeError(f"deploy/make-secrets.sh failed ({result.returncode}): {result.stderr.strip()}")


def rewrite_for_loopback(repo, flags, port, health_port, scratch):
    """The flags with everything host-specific pointed into `scratch` on loopback; the
    token and TLS files are the ones deploy/make-secrets.sh makes there."""
    rewritten = []
    generated = scratch / "secrets"
    if any(name in SECRET_FLAGS for name, _ in flags):
        make_secrets(repo, generated)
    for name, value in flags:
        if name == "listen":
            value = f"127.0.0.1:{port}"
        elif name == "health-listen":
            value = f"127.0.0.1:{health_port}"
        elif name == "data-dir":
            value = str(scratch / "data")
            os.makedirs(value, exist_ok=True)
        elif name == "auth-token-file":
            value = str(generated / "token")
        elif name == "tls-cert":
            value = str(generated / "tls.crt")
        elif name == "tls-key":
            value = str(generated / "tls.key")
        rewritten.append((name, value))
    return rewritten


def probe_health(cli, port, token_file, timeout, ca_file=None):
    """Exit status of `modalfold health`, or None if it did not finish in time."""
    argv = [cli, "health", "--server", f"127.0.0.1:{port}"]
    if token_file:
        argv += ["--token-file", token_file]
    if ca_file:
        argv += ["--tls-ca", ca_file]
    try:
        return subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, timeout=timeout).returncode
    except subprocess.TimeoutExpired:
        return None


def log_tail(path, lines=20):
    try:
        return "\n    ".join(Path(path).read_text(errors="replace").splitlines()[-lines:]) or "(empty)"
    except OSError:
        return "(no log)"


def run_daemon(repo, label, daemon, cli, flags, probe_with_token, args, problems):
    """Starts the daemon with `flags` on a free loopback port, probes, stops it."""
    with tempfile.TemporaryDirectory(prefix="modalfold-deploy-check-") as scratch_name:
        scratch = Path(scratch_name)
        port = free_loopback_port()
        health_port = free_loopback_port()
        try:
            flags = rewrite_for_loopback(repo, flags, port, health_port, scratch)
        except (RuntimeError, subprocess.TimeoutExpired) as error:
            problems.add(label, str(error))
            return
        token_file = dict(flags).get("auth-token-file")
        ca_file = str(scratch / "secrets" / "ca.crt") if "tls-cert" in dict(flags) else None
        argv = [daemon] + [w for name, value in flags for w in (f"--{name}", value)]
        # Probes without a token ask the health port (plaintext), as the Kubernetes ones do.
        probe_port, probe_ca = port, ca_file
        if not probe_with_token and "health-listen" in dict(flags):
            probe_port, probe_ca = health_port, None

        # Nothing listens yet: a probe that passes now would prove nothing later.
        if probe_health(cli, probe_port, token_file, args.probe_timeout, probe_ca) == 0:
            problems.add(label, f"`modalfold health` exits 0 with nothing listening on 127.0.0.1:{probe_port}")
            return

        log_path = scratch / "daemon.log"
        with open(log_path, "wb") as log:
            try:
                process = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                           start_new_session=True)
            except OSError as error:
                problems.add(label, f"cannot start {daemon}: {error}")
                return
        try:
            deadline = time.monotonic() + args.start_timeout
            healthy = False
            while time.monotonic() < deadline and process.poll() is None:
                remaining = max(0.5, deadline - time.monotonic())
                if probe_health(cli, probe_port, token_file if probe_with_token else None,
                                min(args.probe_timeout, remaining), probe_ca) == 0:
                    healthy = True
                    break
                time.sleep(0.2)
            if not healthy:
                if process.poll() is not None:
                    problems.add(label, f"daemon exited with status {process.returncode} before serving health\n"
                                        f"  command: {shlex.join(argv)}\n  log:\n    {log_tail(log_path)}")
                elif not probe_with_token and token_file and probe_health(cli, port, token_file,
                                                                          args.probe_timeout, ca_file) == 0:
                    problems.add(label, "health answers only with the token; the Kubernetes probes send "
                                        "none, so pods would never become Ready: set health-listen (the "
                                        "health port serves health without a token)")
                else:
                    problems.add(label, f"no SERVING answer within {args.start_timeout:g} s\n"
                                        f"  command: {shlex.join(argv)}\n  log:\n    {log_tail(log_path)}")
                return
            # With a token the main port answers nothing without it, health included.
            if token_file and probe_health(cli, port, None, args.probe_timeout, ca_file) == 0:
                problems.add(label, f"127.0.0.1:{port} answers health without the token")
            process.send_signal(signal.SIGTERM)
            try:
                status = process.wait(timeout=args.stop_timeout)
            except subprocess.TimeoutExpired:
                problems.add(label, f"still running {args.stop_timeout:g} s after SIGTERM\n"
                                    f"  log:\n    {log_tail(log_path)}")
                return
            problems.expect(status == 0, label, f"exit status {status} after SIGTERM, expected 0\n"
                                                f"  log:\n    {log_tail(log_path)}")
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()


def check_daemon_flags(repo, args):
    problems = Problems()
    for binary in (args.daemon, args.cli):
        if not os.access(binary, os.X_OK):
            problems.add(binary, "not an executable file")
    if problems.items:
        return problems

    by_kind = k8s_documents(repo, problems)
    configmap = k8s_one(by_kind, "ConfigMap", problems)
    if configmap is not None:
        flags = configmap_flags(configmap)
        check_flags(flags, configmap["__file__"], problems)
        # Probed without the token, as the Kubernetes probes are.
        run_daemon(repo, f"{configmap['__file__']} flags", args.daemon, args.cli, flags, False, args, problems)

    argv, _ = unit_exec_start(repo, problems)
    if argv is not None:
        where = f"{repo.rel(repo.unit)} ExecStart flags"
        flags = parse_flags(argv[1:], where, problems)
        check_flags(flags, where, problems)
        run_daemon(repo, where, args.daemon, args.cli, flags, True, args, problems)
    return problems


# --------------------------------------------------------------------------------
# (e) secrets

# What a committed secret looks like: a PEM block, the old placeholder, a long run of hex or
# base64 (a token, a key), a Secret's literal data.
LITERAL_SECRETS = (
    (re.compile(r"-----BEGIN [A-Z ]*(PRIVATE KEY|CERTIFICATE)-----"), "a PEM block"),
    (re.compile(r"replace-me", re.IGNORECASE), "a placeholder secret"),
    (re.compile(r"(?<![0-9A-Za-z])[0-9a-fA-F]{32,}(?![0-9A-Za-z])"), "a long hex string (a token?)"),
    (re.compile(r"(?<![0-9A-Za-z+/])[0-9A-Za-z+/]{40,}={0,2}(?![0-9A-Za-z+/=])"), "a long base64 string"),
)


def shipped_files(repo):
    """Every file under deploy/ that a setup applies or runs (not the generated secrets)."""
    for path in sorted(repo.deploy.rglob("*")):
        relative = path.relative_to(repo.deploy)
        if path.is_file() and relative.parts[0] != "secrets" and path.suffix != ".md":
            yield path


def check_no_literal_secrets(repo, problems):
    for path in shipped_files(repo):
        where = repo.rel(path)
        text = path.read_text(errors="replace")
        for number, line in enumerate(text.splitlines(), 1):
            for pattern, what in LITERAL_SECRETS:
                if pattern.search(line):
                    problems.add(f"{where}:{number}", f"holds {what}; secrets come from deploy/make-secrets.sh")
            if re.search(r"(^|\s|\[|\")--insecure\b", line) and path.suffix in (".yaml", ".service", ""):
                problems.add(f"{where}:{number}", "a shipped setup must not run --insecure")
        if path.suffix == ".yaml":
            for document in load_yaml_documents(path, problems, where):
                if isinstance(document, dict) and document.get("kind") == "Secret":
                    problems.add(where, f"Secret {document.get('metadata', {}).get('name')!r} is written in a "
                                        "manifest; generate it (deploy/kustomization.yaml secretGenerator)")
                if isinstance(document, dict):
                    for generator in document.get("secretGenerator", []) or []:
                        problems.expect(not generator.get("literals"), where,
                                        f"secretGenerator {generator.get('name')!r} holds literals")


def openssl(*args):
    return subprocess.run(["openssl", *args], stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=60)


def check_make_secrets(repo, problems):
    where = repo.rel(repo.make_secrets)
    with tempfile.TemporaryDirectory(prefix="modalfold-secrets-check-") as scratch_name:
        target = Path(scratch_name) / "secrets"
        try:
            make_secrets(repo, target)
        except (RuntimeError, subprocess.TimeoutExpired) as error:
            problems.add(where, str(error))
            return
        for name in SECRET_FILES:
            problems.expect((target / name).is_file(), where, f"did not write {name}")
        if problems.items:
            return
        for name in ("token", "tls.key", "ca.key"):
            mode = (target / name).stat().st_mode & 0o777
            problems.expect(mode == 0o600, where, f"{name} has mode {mode:o}, expected 600")
        token = (target / "token").read_text().strip()
        problems.expect(re.fullmatch(r"[0-9a-f]{64}", token) is not None, where,
                        "token is not 256 random bits in hex")
        verified = openssl("verify", "-CAfile", str(target / "ca.crt"), str(target / "tls.crt"))
        problems.expect(verified.returncode == 0, where, f"tls.crt does not verify against ca.crt: {verified.stderr}")
        names = openssl("x509", "-in", str(target / "tls.crt"), "-noout", "-ext", "subjectAltName").stdout
        for name in ("DNS:localhost", "IP Address:127.0.0.1", "DNS:modalfold.modalfold.svc.cluster.local",
                     "DNS:*.modalfoldd-headless.modalfold.svc.cluster.local"):
            problems.expect(name in names, where, f"tls.crt does not name {name} (has: {names.strip()})")
        # A second run keeps what exists (rotating would lock every client out); --force replaces.
        make_secrets(repo, target)
        problems.expect((target / "token").read_text().strip() == token, where, "a second run replaced the token")
        forced = subprocess.run(["bash", str(repo.make_secrets), "--force", str(target)],
                                stdin=subprocess.DEVNULL, capture_output=True, timeout=120)
        problems.expect(forced.returncode == 0 and (target / "token").read_text().strip() != token, where,
                        "--force did not make a new token")


def check_kustomize_render(repo, problems):
    """With kubectl: deploy/ renders only with generated secrets, which then reach the pods."""
    kubectl = shutil.which("kubectl")
    if kubectl is None:
        print("check_deploy secrets: kubectl not found; the kustomize rendering was not checked")
        return
    where = repo.rel(repo.root_kustomization)
    with tempfile.TemporaryDirectory(prefix="modalfold-kustomize-check-") as scratch_name:
        copy = Path(scratch_name) / "deploy"
        shutil.copytree(repo.deploy, copy, ignore=shutil.ignore_patterns("secrets"))
        bare = subprocess.run([kubectl, "kustomize", str(copy)], capture_output=True, text=True, timeout=120)
        problems.expect(bare.returncode != 0, where,
                        "renders without deploy/make-secrets.sh's files: some Secret comes from elsewhere")
        make_secrets(repo, copy / "secrets")
        rendered = subprocess.run([kubectl, "kustomize", str(copy)], capture_output=True, text=True, timeout=120)
        if not problems.expect(rendered.returncode == 0, where, f"kubectl kustomize failed: {rendered.stderr}"):
            return
        documents = [d for d in yaml.safe_load_all(rendered.stdout) if isinstance(d, dict)]
        secrets_made = {d["metadata"]["name"]: d for d in documents if d.get("kind") == "Secret"}
        token = (copy / "secrets" / "token").read_text()
        data = [base64.b64decode(v).decode(errors="replace") for d in secrets_made.values()
                for v in (d.get("data") or {}).values()]
        problems.expect(token in data, where, "the rendered Secrets do not carry make-secrets.sh's token")
        referenced = set(re.findall(r"(?:secretName|name): (modalfold\S*-[a-z0-9]{10})\b", rendered.stdout))
        problems.expect(referenced >= set(secrets_made), where,
                        f"generated Secrets {sorted(secrets_made)} are not all mounted ({sorted(referenced)})")


def check_secrets(repo):
    problems = Problems()
    check_no_literal_secrets(repo, problems)
    check_make_secrets(repo, problems)
    if not problems.items:
        check_kustomize_render(repo, problems)
    return problems


# --------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repo", default=Path(__file__).resolve().parents[2],
                        help="repository root (default: two levels above this script)")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("dockerfile-matches-ci", help="Dockerfile and .ci/run call the same scripts")
    commands.add_parser("manifests", help="YAML parses; ports, flags and names agree")
    commands.add_parser("envoy-session-key", help="Envoy hashes on the client's session key")
    commands.add_parser("secrets", help="no literal secret in deploy/; make-secrets.sh works")
    daemon = commands.add_parser("daemon-flags", help="daemon runs with the shipped flags")
    daemon.add_argument("--daemon", required=True, help="path of modalfoldd")
    daemon.add_argument("--cli", required=True, help="path of modalfold")
    daemon.add_argument("--start-timeout", type=float, default=10.0, help="seconds to reach SERVING")
    daemon.add_argument("--stop-timeout", type=float, default=15.0, help="seconds to exit after SIGTERM")
    daemon.add_argument("--probe-timeout", type=float, default=3.0, help="seconds per health probe")
    args = parser.parse_args()

    repo = Repo(args.repo)
    if args.command == "dockerfile-matches-ci":
        problems = check_dockerfile_matches_ci(repo)
    elif args.command == "manifests":
        problems = check_manifests(repo)
    elif args.command == "envoy-session-key":
        problems = check_envoy_session_key(repo)
    elif args.command == "secrets":
        problems = check_secrets(repo)
    else:
        problems = check_daemon_flags(repo, args)

    for item in problems.items:
        print(f"FAIL {item}")
    print(f"check_deploy {args.command}: {'FAILED' if problems.items else 'OK'}")
    return 1 if problems.items else 0


if __name__ == "__main__":
    sys.exit(main())
