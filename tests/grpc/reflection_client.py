#!/usr/bin/env python3
"""Calls modalfoldd as any gRPC tool does: through server reflection only (docs/grpc.md).

No code generated from proto/: the script asks the daemon's reflection service
(grpc.reflection.v1alpha, what libgrpc++ serves) for the file descriptors of
modalfold.v1.ModalFold, builds the message classes from them at run time, and calls
CreateSession, GetSession, ComputeModes (a server stream) and DeleteSession with requests
written in proto3 JSON. Every call carries the bearer token as `authorization` metadata,
reflection's too: with tokens the daemon serves nothing without one. It checks the answers
a free sheet must give, and that a call without the token, reflection or ModalFold, is
refused as UNAUTHENTICATED.

Needs Debian's python3-grpcio and python3-protobuf. Exit 0 when all holds, else 1.
"""
import argparse
import json
import secrets
import sys
import tempfile
from pathlib import Path

import grpc
from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
from loopback_daemon import LoopbackDaemon, scaled  # noqa: E402

SERVICE = "modalfold.v1.ModalFold"
REFLECTION_METHOD = "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"
CALL_SECONDS = scaled(60)
MODE_COUNT = 8
RIGID_MODES = 6  # a free sheet: three translations, three rotations
SCENE = {
    "name": "reflection client",
    "mesh": {"rectangle": {"width": 0.2, "height": 0.2, "nx": 6, "ny": 6, "pattern": "alternating"}},
    "material": {"isotropic": {"youngs_modulus": 4e6, "poisson_ratio": 0.2, "thickness": 0.001,
                               "density": 500}},
}


def message_class(pool, full_name):
    descriptor = pool.FindMessageTypeByName(full_name)
    if hasattr(message_factory, "GetMessageClass"):  # protobuf >= 4.22
        return message_factory.GetMessageClass(descriptor)
    return message_factory.MessageFactory(pool).GetPrototype(descriptor)


def reflection_messages():
    """The request and response classes of the reflection protocol, described here field by
    field (the part this script uses) rather than compiled: python3-grpcio ships no stubs."""
    proto = descriptor_pb2.FileDescriptorProto(name="reflection_subset.proto",
                                               package="grpc.reflection.v1alpha", syntax="proto3")
    field = descriptor_pb2.FieldDescriptorProto
    optional, repeated = field.LABEL_OPTIONAL, field.LABEL_REPEATED

    def message(name, fields, oneof=None):
        m = proto.message_type.add(name=name)
        if oneof:
            m.oneof_decl.add(name=oneof)
        for number, field_name, kind, label, type_name, in_oneof in fields:
            f = m.field.add(name=field_name, number=number, type=kind, label=label)
            if type_name:
                f.type_name = ".grpc.reflection.v1alpha." + type_name
            if in_oneof:
                f.oneof_index = 0

    string, bytes_, int32, msg = field.TYPE_STRING, field.TYPE_BYTES, field.TYPE_INT32, field.TYPE_MESSAGE
    message("ServerReflectionRequest", [
        (1, "host", string, optional, None, False),
        (3, "file_by_filename", string, optional, None, True),
        (4, "file_containing_symbol", string, optional, None, True),
        (7, "list_services", string, optional, None, True),
    ], oneof="message_request")
    message("FileDescriptorResponse", [(1, "file_descriptor_proto", bytes_, repeated, None, False)])
    message("ServiceResponse", [(1, "name", string, optional, None, False)])
    message("ListServiceResponse", [(1, "service", msg, repeated, "ServiceResponse", False)])
    message("ErrorResponse", [(1, "error_code", int32, optional, None, False),
                              (2, "error_message", string, optional, None, False)])
    message("ServerReflectionResponse", [
        (1, "valid_host", string, optional, None, False),
        (4, "file_descriptor_response", msg, optional, "FileDescriptorResponse", True),
        (6, "list_services_response", msg, optional, "ListServiceResponse", True),
        (7, "error_response", msg, optional, "ErrorResponse", True),
    ], oneof="message_response")
    pool = descriptor_pool.DescriptorPool()
    pool.Add(proto)
    return (message_class(pool, "grpc.reflection.v1alpha.ServerReflectionRequest"),
            message_class(pool, "grpc.reflection.v1alpha.ServerReflectionResponse"))


def ask_reflection(channel, requests, metadata):
    """One ServerReflectionInfo stream: a response per request (given as field -> value)."""
    request_class, response_class = reflection_messages()
    call = channel.stream_stream(REFLECTION_METHOD, request_serializer=request_class.SerializeToString,
                                 response_deserializer=response_class.FromString)
    responses = list(call(iter([request_class(**r) for r in requests]), timeout=CALL_SECONDS,
                          metadata=metadata))
    for response in responses:
        if response.WhichOneof("message_response") == "error_response":
            raise RuntimeError(f"reflection: {response.error_response.error_message}")
    return responses


def service_pool(channel, metadata):
    """A descriptor pool holding modalfold.v1 as the server describes it (with dependencies)."""
    listed, files = ask_reflection(channel, [{"list_services": ""}, {"file_containing_symbol": SERVICE}],
                                   metadata)
    names = [s.name for s in listed.list_services_response.service]
    if SERVICE not in names:
        raise RuntimeError(f"reflection lists {names}, not {SERVICE}")
    protos = {}
    for blob in files.file_descriptor_response.file_descriptor_proto:
        proto = descriptor_pb2.FileDescriptorProto.FromString(blob)
        protos[proto.name] = proto
    pool = descriptor_pool.DescriptorPool()
    added = set()
    while len(added) < len(protos):  # dependencies first, in whatever order they came
        ready = [p for name, p in protos.items()
                 if name not in added and all(d in added for d in p.dependency)]
        if not ready:
            raise RuntimeError(f"reflection sent files with missing dependencies: {sorted(protos)}")
        for proto in ready:
            pool.Add(proto)
            added.add(proto.name)
    return pool


class DynamicStub:
    """Calls methods of one service by name, with JSON requests and dict answers."""

    def __init__(self, channel, pool, service, metadata):
        self.channel, self.pool, self.metadata = channel, pool, metadata
        self.service = pool.FindServiceByName(service)

    def _method(self, name):
        method = self.service.methods_by_name[name]
        request = message_class(self.pool, method.input_type.full_name)
        response = message_class(self.pool, method.output_type.full_name)
        path = f"/{self.service.full_name}/{name}"
        kind = self.channel.unary_stream if method.server_streaming else self.channel.unary_unary
        return kind(path, request_serializer=request.SerializeToString,
                    response_deserializer=response.FromString), request

    def call(self, name, request_json, metadata=None):
        callable_, request_class = self._method(name)
        request = json_format.Parse(request_json, request_class())
        answer = callable_(request, timeout=CALL_SECONDS,
                           metadata=self.metadata if metadata is None else metadata)
        if self.service.methods_by_name[name].server_streaming:
            return [json_format.MessageToDict(m, preserving_proto_field_name=True) for m in answer]
        return json_format.MessageToDict(answer, preserving_proto_field_name=True)


def check(condition, what, problems):
    if not condition:
        problems.append(what)


def exercise(address, token, problems):
    with grpc.insecure_channel(address) as channel:
        authorization = [("authorization", f"Bearer {token}")]
        for metadata, what in (([], "without a token"), ([("authorization", "Bearer wrong")], "with a wrong token")):
            try:
                ask_reflection(channel, [{"list_services": ""}], metadata)
                problems.append(f"reflection {what} was not refused")
            except grpc.RpcError as error:
                check(error.code() == grpc.StatusCode.UNAUTHENTICATED,
                      f"reflection {what}: {error.code()}, expected UNAUTHENTICATED", problems)
        pool = service_pool(channel, authorization)
        stub = DynamicStub(channel, pool, SERVICE, authorization)

        try:
            stub.call("ListSessions", "{}", metadata=[])
            problems.append("ListSessions without the token was not refused")
        except grpc.RpcError as error:
            check(error.code() == grpc.StatusCode.UNAUTHENTICATED,
                  f"without the token: {error.code()}, expected UNAUTHENTICATED", problems)

        session = stub.call("CreateSession", json.dumps({"scene": SCENE}))
        session_id = session.get("id", "")
        check(len(session_id) == 32, f"CreateSession gave id {session_id!r}", problems)
        check(session["summary"]["vertex_count"] == 49, f"summary {session['summary']}", problems)
        again = stub.call("GetSession", json.dumps({"session_id": session_id}))
        check(again["id"] == session_id, "GetSession returned another session", problems)

        events = stub.call("ComputeModes", json.dumps(
            {"session_id": session_id, "count": MODE_COUNT, "mass": "MASS_MODEL_LUMPED"}))
        results = [e["result"] for e in events if "result" in e]
        check(len(results) == 1, f"ComputeModes sent {len(results)} results", problems)
        check(any("phase" in e for e in events), "ComputeModes sent no phase event", problems)
        if results:
            result = results[0]
            eigenvalues = result.get("eigenvalues", [])
            print(f"eigenvalues [s^-2]: {' '.join(f'{v:.6g}' for v in eigenvalues)}")
            check(len(eigenvalues) == MODE_COUNT, f"{len(eigenvalues)} eigenvalues", problems)
            check(result.get("rigid_mode_count") == RIGID_MODES,
                  f"rigid_mode_count {result.get('rigid_mode_count')}", problems)
            check(eigenvalues == sorted(eigenvalues), "eigenvalues not ascending", problems)
            check(len(eigenvalues) > RIGID_MODES and eigenvalues[RIGID_MODES] > 0,
                  "the first elastic eigenvalue is not > 0", problems)

        stub.call("DeleteSession", json.dumps({"session_id": session_id}))
        try:
            stub.call("GetSession", json.dumps({"session_id": session_id}))
            problems.append("the deleted session is still there")
        except grpc.RpcError as error:
            check(error.code() == grpc.StatusCode.NOT_FOUND, f"after delete: {error.code()}", problems)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--daemon", required=True, help="path of modalfoldd")
    args = parser.parse_args()
    problems = []
    with tempfile.TemporaryDirectory(prefix="modalfold-reflection-") as scratch:
        token = secrets.token_hex(32)
        token_file = Path(scratch) / "token"
        token_file.write_text(token + "\n")
        try:
            with LoopbackDaemon(args.daemon, scratch, ["--auth-token-file", str(token_file)]) as daemon:
                exercise(daemon.address, token, problems)
        except (RuntimeError, grpc.RpcError) as error:
            problems.append(str(error))
    for problem in problems:
        print(f"reflection_client: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
