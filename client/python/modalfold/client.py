"""Client of the modalfold.v1.ModalFold service, mirroring the C++ client (client/client.h):
bearer token and session routing metadata on every call, a proposed session id on
CreateSession, mesh files read here and sent inline. Streams are iterated as they arrive."""

import time
import uuid

import grpc
import numpy as np

from modalfold.arrays import assemble_chunks
from modalfold.errors import ModalfoldError
from modalfold.results import DesignIteration, Modes, Step
from modalfold.scenes import scene_message
from modalfold.v1 import scene_pb2, service_pb2, service_pb2_grpc

# server/ids.h: the metadata key a proxy hashes on to pin a session to one replica.
SESSION_METADATA_KEY = "x-modalfold-session"
# Deadlines as the C++ client's CallDeadlines [s].
UNARY_TIMEOUT_S = 30.0
STREAM_TIMEOUT_S = 600.0
# Retries of idempotent unary calls (and WatchJob reconnects) on UNAVAILABLE, as the C++
# client's RetryPolicy: attempts including the first, then exponential backoff [s].
RETRY_ATTEMPTS = 4
INITIAL_BACKOFF_S = 0.2
BACKOFF_MULTIPLIER = 2.0
MAX_BACKOFF_S = 5.0
# WatchJob streams that break with these are resumed: the server sends the latest state first.
_RESUMABLE = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED)
# Mode vectors and step positions of big sheets exceed gRPC's 4 MB default (-1 = no limit).
_CHANNEL_OPTIONS = [("grpc.max_receive_message_length", -1)]

_MASS = {"lumped": scene_pb2.MASS_MODEL_LUMPED, "none": scene_pb2.MASS_MODEL_NONE}
_SPACE = {"position": service_pb2.MODE_SPACE_POSITION, "strain": service_pb2.MODE_SPACE_STRAIN}
_METHOD = {"strain-space": service_pb2.EXTRAPOLATION_METHOD_STRAIN_SPACE,
           "linear": service_pb2.EXTRAPOLATION_METHOD_LINEAR,
           "compliant": service_pb2.EXTRAPOLATION_METHOD_COMPLIANT}


def _choice(table, value, field):
    if value not in table:
        raise ModalfoldError.invalid(field, f"{value!r} is not one of {', '.join(table)}")
    return table[value]


def _mode_weights(modes):
    """An int, a list of ints, a {mode: weight} dict or (mode, weight) pairs."""
    if isinstance(modes, (int, np.integer)):
        modes = [modes]
    items = modes.items() if isinstance(modes, dict) else modes
    weights = []
    for item in items:
        mode, weight = item if isinstance(item, (tuple, list)) else (item, 0.0)
        weights.append(service_pb2.ModeWeight(mode=int(mode), weight=float(weight)))
    return weights


class Client:
    """A channel to modalfoldd at `address` ("host:port"). `token`: the bearer token sent as
    `authorization: Bearer <token>`; `tls_ca`: a PEM file (path) or PEM bytes of the roots
    to verify the server with, else plaintext."""

    def __init__(self, address, token=None, tls_ca=None, timeout=UNARY_TIMEOUT_S,
                 stream_timeout=STREAM_TIMEOUT_S, retry_attempts=RETRY_ATTEMPTS):
        self.address = address
        self.retry_attempts = max(1, retry_attempts)
        self.timeout = timeout
        self.stream_timeout = stream_timeout
        self._token = token.strip() if token else None
        if tls_ca is None:
            self._channel = grpc.insecure_channel(address, options=_CHANNEL_OPTIONS)
        else:
            roots = tls_ca if isinstance(tls_ca, bytes) else _read_pem(tls_ca)
            self._channel = grpc.secure_channel(address, grpc.ssl_channel_credentials(roots),
                                                options=_CHANNEL_OPTIONS)
        self._stub = service_pb2_grpc.ModalFoldStub(self._channel)
        self._routing_keys = {}

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- sessions ----

    def create_session(self, scene=None, *, vertices=None, faces=None):
        """A session of `scene` (a scene file, a proto3-JSON dict or a Scene message), its mesh
        replaced by `vertices` (n, 3) and `faces` (m, 3) when given."""
        request = service_pb2.CreateSessionRequest(scene=scene_message(scene, vertices, faces))
        # Chosen here and sent as the routing key (server/ids.h: 32 lower-case hex digits).
        proposed_id = uuid.uuid4().hex
        session = self._unary(self._stub.CreateSession, request, proposed_id)
        self._routing_keys[session.id] = session.routing_key or session.id
        return Session(self, session)

    def session(self, session_id):
        """An existing session."""
        return Session(self, self._unary(self._stub.GetSession,
                                         service_pb2.GetSessionRequest(session_id=session_id), session_id,
                                         idempotent=True))

    def sessions(self):
        """Every session, all pages."""
        sessions, request = [], service_pb2.ListSessionsRequest()
        while True:
            response = self._unary(self._stub.ListSessions, request, None, idempotent=True)
            sessions.extend(Session(self, s) for s in response.sessions)
            if not response.next_page_token:
                return sessions
            request.page_token = response.next_page_token

    def job(self, job_id):
        """An existing design job, to watch or cancel."""
        return DesignJob(self, self._unary(self._stub.GetJob, service_pb2.GetJobRequest(job_id=job_id),
                                           self._session_of_job(job_id), idempotent=True))

    # ---- plumbing ----

    def _metadata(self, session_id):
        metadata = []
        if self._token:
            metadata.append(("authorization", f"Bearer {self._token}"))
        if session_id:
            metadata.append((SESSION_METADATA_KEY, self._routing_keys.get(session_id, session_id)))
        return metadata

    def _session_of_job(self, job_id):
        # A job id is "<session id>-<32 hex digits>" (server/ids.h).
        return job_id.rsplit("-", 1)[0] if "-" in job_id else None

    def _unary(self, method, request, session_id, idempotent=False):
        """One call; an idempotent one is retried on UNAVAILABLE. Calls that create or delete
        are not: a repeat after a lost reply would create twice or report NOT_FOUND."""
        attempts = self.retry_attempts if idempotent else 1
        for attempt in range(1, attempts + 1):
            try:
                return method(request, metadata=self._metadata(session_id), timeout=self.timeout)
            except grpc.RpcError as error:
                if error.code() != grpc.StatusCode.UNAVAILABLE or attempt == attempts:
                    raise ModalfoldError.from_rpc_error(error, self.address) from None
            time.sleep(self.backoff_s(attempt))

    def backoff_s(self, attempt):
        """The pause after failed attempt `attempt` (1-based)."""
        return min(INITIAL_BACKOFF_S * BACKOFF_MULTIPLIER ** (attempt - 1), MAX_BACKOFF_S)

    def _stream(self, method, request, session_id):
        return method(request, metadata=self._metadata(session_id), timeout=self.stream_timeout)

    def _error(self, error):
        return ModalfoldError.from_rpc_error(error, self.address)


class Session:
    """A session on the server: a validated scene and its assembled sheet."""

    def __init__(self, client, message):
        self._client = client
        self.message = message
        self.id = message.id
        self.summary = message.summary

    @property
    def vertex_count(self):
        return self.summary.vertex_count

    def delete(self):
        self._client._unary(self._client._stub.DeleteSession,
                            service_pb2.DeleteSessionRequest(session_id=self.id), self.id)

    def modes(self, count, mass="lumped", shapes=True):
        """The first `count` eigenpairs (rigid modes included): eigenvalues (count,) and, with
        `shapes`, the position-space mode shapes (count, n, 3)."""
        request = service_pb2.ComputeModesRequest(session_id=self.id, count=count,
                                                  mass=_choice(_MASS, mass, "mass"))
        result = None
        try:
            for event in self._client._stream(self._client._stub.ComputeModes, request, self.id):
                if event.HasField("result"):
                    result = event.result
        except grpc.RpcError as error:
            raise self._client._error(error) from None
        if result is None:
            raise ModalfoldError(grpc.StatusCode.INTERNAL, "ComputeModes ended without a result")
        vectors = None
        if shapes:
            vectors = np.stack([self.mode(k, mass=mass) for k in range(len(result.eigenvalues))])
        return Modes.from_wire(result, vectors)

    def mode(self, index, space="position", mass="lumped"):
        """Mode `index` (rigid included) of computed modes: (n, 3) in position space, one value
        per hinge (or three per triangle) in strain space."""
        request = service_pb2.GetModeRequest(session_id=self.id, mode=index,
                                             space=_choice(_SPACE, space, "space"),
                                             mass=_choice(_MASS, mass, "mass"),
                                             precision=service_pb2.PRECISION_DOUBLE)
        try:
            values = assemble_chunks(self._client._stream(self._client._stub.GetMode, request, self.id))
        except grpc.RpcError as error:
            raise self._client._error(error) from None
        except ValueError as error:
            raise ModalfoldError(grpc.StatusCode.INTERNAL, f"mode {index}: {error}") from None
        return values.reshape(-1, 3) if space == "position" else values

    def extrapolate(self, modes, *, max_fold_angle=None, max_linearised_fold_angle=None,
                    max_coefficient=None, steps=0, fixed_steps=False, method="strain-space",
                    mass="lumped", positions_every=1, fold_angle_tolerance=0.0):
        """Folds along a blend of `modes` (an index, a list, or {mode: weight}); iterate the
        result for its steps as they stream. One schedule end: the measured largest fold
        angle of the last step [deg], the linearised one, or the modal coefficient."""
        schedule = service_pb2.Schedule(steps=steps, fixed_steps=fixed_steps,
                                        fold_angle_tolerance_deg=fold_angle_tolerance)
        if max_fold_angle is not None:
            schedule.max_fold_angle_deg = max_fold_angle
        if max_linearised_fold_angle is not None:
            schedule.max_linearised_fold_angle_deg = max_linearised_fold_angle
        if max_coefficient is not None:
            schedule.max_coefficient = max_coefficient
        request = service_pb2.ExtrapolateRequest(
            session_id=self.id, modes=_mode_weights(modes), method=_choice(_METHOD, method, "method"),
            schedule=schedule, mass=_choice(_MASS, mass, "mass"), positions_every=positions_every,
            positions_precision=service_pb2.PRECISION_DOUBLE)
        return Extrapolation(self._client, request)

    def design(self, modes, *, sphere=None, box=None, target_mesh=None, max_iterations=0,
               rigid=False, initial_coefficients=None, mass="lumped"):
        """Starts an inverse-design job over the coefficients of `modes`: fit into `sphere`
        ((cx, cy, cz), r), `box` ((min xyz), (max xyz)) and/or onto `target_mesh` (n, 3)
        positions. Iterate the job for its iterations; cancel() stops it."""
        objective = service_pb2.DesignObjective()
        if sphere is not None:
            centre, radius = sphere
            objective.sphere.center.extend(float(x) for x in centre)
            objective.sphere.radius = float(radius)
        if box is not None:
            low, high = box
            objective.box.min.extend(float(x) for x in low)
            objective.box.max.extend(float(x) for x in high)
        if target_mesh is not None:
            objective.target_mesh.vertices.extend(np.asarray(target_mesh, dtype=np.float64).ravel().tolist())
        spec = service_pb2.DesignSpec(modes=[int(m) for m in modes], objective=objective,
                                      rigid_parameters=rigid, max_iterations=max_iterations,
                                      mass=_choice(_MASS, mass, "spec.mass"))
        if initial_coefficients is not None:
            spec.initial_coefficients.extend(float(c) for c in initial_coefficients)
        job = self._client._unary(self._client._stub.StartDesignJob,
                                  service_pb2.StartDesignJobRequest(session_id=self.id, spec=spec), self.id)
        return DesignJob(self._client, job)


class Extrapolation:
    """An Extrapolate call: iterating yields each Step as it streams; afterwards `summary`
    holds the ExtrapolationSummary message. cancel() (or leaving the loop) ends the call."""

    def __init__(self, client, request):
        self._client = client
        self._request = request
        self._call = None
        self._cancelled = False
        self.summary = None

    def __iter__(self):
        if self._call is not None:
            raise RuntimeError("an extrapolation streams once")
        self._call = self._client._stream(self._client._stub.Extrapolate, self._request,
                                          self._request.session_id)
        try:
            for event in self._call:
                kind = event.WhichOneof("event")
                if kind == "step":
                    yield Step.from_wire(event.step)
                elif kind == "summary":
                    self.summary = event.summary
        except grpc.RpcError as error:
            if not (self._cancelled and error.code() == grpc.StatusCode.CANCELLED):
                raise self._client._error(error) from None
        finally:
            self._call.cancel()  # no-op when the stream has ended; stops it when the loop was left

    def cancel(self):
        self._cancelled = True
        if self._call is not None:
            self._call.cancel()


class DesignJob:
    """A design job. Iterating watches it (WatchJob) and yields each new DesignIteration
    until the job is done; a failed job raises ModalfoldError with the job's error code.
    `job` is the latest Job message; cancel() asks the server to stop the job."""

    def __init__(self, client, job):
        self._client = client
        self.job = job
        self.id = job.id

    @property
    def state(self):
        """"QUEUED", "RUNNING", "SUCCEEDED", "FAILED" or "CANCELLED"."""
        return service_pb2.JobState.Name(self.job.state).removeprefix("JOB_STATE_")

    @property
    def done(self):
        return self.job.done

    @property
    def result(self):
        """The DesignResult message (also for a cancelled job: its last iterate)."""
        return self.job.result

    def __iter__(self):
        seen, failed_connections = 0, 0
        if self.job.done:  # a finished job (client.job(id)): its history as it stands
            yield from (DesignIteration.from_wire(i) for i in self.job.history)
        while not self.job.done:
            call = self._client._stream(self._client._stub.WatchJob,
                                        service_pb2.WatchJobRequest(job_id=self.id), self.job.session_id)
            received, broken = False, None
            try:
                for job in call:
                    received, failed_connections = True, 0
                    self.job = job
                    for iteration in job.history[seen:]:
                        yield DesignIteration.from_wire(iteration)
                    seen = len(job.history)
                    if job.done:
                        break
            except grpc.RpcError as error:
                if error.code() not in _RESUMABLE:
                    raise self._client._error(error) from None
                broken = error
            finally:
                call.cancel()
            if self.job.done:
                break
            # The stream broke or ended before the job was done: resume, as the C++ client.
            if not received:
                failed_connections += 1
            if failed_connections >= self._client.retry_attempts:
                raise (self._client._error(broken) if broken else
                       ModalfoldError(grpc.StatusCode.UNAVAILABLE, f"job {self.id}: watch keeps ending early"))
            time.sleep(self._client.backoff_s(max(1, failed_connections)))
        if self.job.state == service_pb2.JOB_STATE_FAILED:
            name = self.job.error_code
            code = grpc.StatusCode[name] if name in grpc.StatusCode.__members__ else grpc.StatusCode.ABORTED
            raise ModalfoldError(code, self.job.error)

    def wait(self):
        """Watches to the end; returns the final Job message."""
        for _ in self:
            pass
        return self.job

    def cancel(self):
        # Idempotent: cancelling a cancelled (or finished) job returns it unchanged.
        self.job = self._client._unary(self._client._stub.CancelJob,
                                       service_pb2.CancelJobRequest(job_id=self.id), self.job.session_id,
                                       idempotent=True)
        return self.job


def _read_pem(path):
    try:
        with open(path, "rb") as stream:
            roots = stream.read()
    except OSError as error:
        raise ModalfoldError.invalid(None, f"TLS CA file '{path}': {error.strerror}") from None
    if not roots.strip():
        raise ModalfoldError.invalid(None, f"TLS CA file '{path}' is empty")
    return roots
