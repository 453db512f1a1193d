"""AcceleGlove gestures and their TCP stream (thesis 2.1.2).

The AcceleGlove (AnthroTronix) carries 6 three-axis accelerometers (one per finger, one on
the back of the palm). The thesis records about 20 samples of each of four gestures (start,
stop, closed, open), recognises a gesture only if its probability exceeds a threshold, and
sends it from the glove's Windows PC to the robot's Linux PC over TCP/IP.

Here:

- :class:`GloveFrame`: one reading, 6 x 3 accelerations [g] and a timestamp [s];
- :class:`GloveSignalModel`: a synthetic glove (gravity seen by each finger segment, per-sample
  hand orientation and finger jitter, sensor noise);
- :class:`GestureClassifier`: Gaussian class-conditional model with a pooled covariance
  (linear discriminant analysis), written with numpy, saved as JSON;
- :class:`ProbabilityFilter`: a gesture only above the probability threshold, else "none";
- :func:`encode_frame` / :class:`FrameDecoder`, :class:`GloveServer` / :class:`GloveClient`:
  the framed TCP stream.

Wire format (version 1), all big-endian::

    offset  size  field
    0       4     magic b"CGGL"
    4       1     version = 1
    5       1     message type = 1 (glove frame)
    6       2     payload length N (uint16) = 80 for a glove frame
    8       N     payload: float64 timestamp [s], then 18 float32 accelerations [g] in sensor
                  order (thumb, index, middle, ring, little, palm), x y z each
    8+N     4     CRC-32 (zlib.crc32) of bytes 0 .. 8+N-1

A receiver that meets a bad magic, version, type or CRC, a wrong or oversized length (more than
MAX_PAYLOAD bytes) or a non-finite value rejects the frame, logs why (logger
``cograsp.operator.glove``), skips one byte and scans for the next magic: the stream goes on.
"""

from __future__ import annotations

import json
import logging
import queue
import socket
import struct
import threading
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.stats import chi2

from cograsp.errors import ConfigError, InvalidMessage

__all__ = [
    "GESTURES",
    "MAGIC",
    "MAX_PAYLOAD",
    "NO_GESTURE",
    "N_SENSORS",
    "PROBABILITY_THRESHOLD",
    "SAMPLES_PER_GESTURE",
    "FrameDecoder",
    "GestureClassifier",
    "GloveClient",
    "GloveFrame",
    "GloveServer",
    "GloveSignalModel",
    "ProbabilityFilter",
    "decode_frame",
    "encode_frame",
]

log = logging.getLogger(__name__)
FloatArray = NDArray[np.float64]

N_SENSORS: Final = 6
"""AcceleGlove: "the data of the fingers and palm are detected through 6 accelerometers. Every
accelerometer outputs x, y and z signals" (thesis 2.1.2)."""
SENSOR_NAMES: Final = ("thumb", "index", "middle", "ring", "little", "palm")
GESTURES: Final = ("start", "stop", "closed", "open")
"""The four gestures of thesis 2.1.2."""
NO_GESTURE: Final = "none"
SAMPLES_PER_GESTURE: Final = 20
""""around 20 group data are recorded for every gesture" (thesis 2.1.2)."""
PROBABILITY_THRESHOLD: Final = 0.9
"""Posterior a gesture needs to be recognised. The thesis uses "a threshold" without a value;
0.9 is a design choice."""
OUTLIER_QUANTILE: Final = 0.999
"""A frame farther (Mahalanobis) from every gesture than this chi-square quantile (18 d.o.f.)
is "none" whatever its posterior (design choice: posteriors alone are confident far away)."""


@dataclass(frozen=True)
class GloveFrame:
    """One glove reading: timestamp_s [s]; accel_g (6, 3) [g], rows in SENSOR_NAMES order."""

    timestamp_s: float
    accel_g: FloatArray

    def __post_init__(self) -> None:
        a = np.array(self.accel_g, dtype=np.float64)
        if a.shape != (N_SENSORS, 3):
            raise InvalidMessage(f"glove frame: accel_g must be (6, 3), got {a.shape}")
        if not (np.all(np.isfinite(a)) and np.isfinite(self.timestamp_s)):
            raise InvalidMessage("glove frame: timestamp and accelerations must be finite")
        a.setflags(write=False)
        object.__setattr__(self, "accel_g", a)
        object.__setattr__(self, "timestamp_s", float(self.timestamp_s))

    @property
    def features(self) -> FloatArray:
        """(18,) the accelerations as one feature vector."""
        return self.accel_g.reshape(-1)


# --------------------------------------------------------------------------- signal model


def _rotation(rx: float, ry: float, rz: float) -> FloatArray:
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


# Each gesture: hand orientation (roll about the forearm x axis, pitch about the lateral y axis,
# in degrees) and the flexion [deg] of the segment carrying each finger sensor (thumb, index,
# middle, ring, little). The thesis names the gestures but not their shapes; these are
# design choices that keep them distinct the way an operator would make them.
GESTURE_SHAPES: Final[dict[str, tuple[tuple[float, float], tuple[float, ...]]]] = {
    "open": ((0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0)),  # flat hand, palm down
    "closed": ((0.0, 0.0), (60.0, 160.0, 165.0, 165.0, 160.0)),  # fist, palm down
    "stop": ((0.0, -80.0), (0.0, 0.0, 0.0, 0.0, 0.0)),  # flat hand raised, fingers up
    "start": ((-90.0, 0.0), (-20.0, 160.0, 165.0, 165.0, 160.0)),  # thumb up, fist on its side
}


@dataclass(frozen=True)
class GloveSignalModel:
    """Synthetic AcceleGlove readings of a static gesture.

    Sensor axes follow thesis Fig. 2.8: with the glove horizontal, z is along gravity and x, y
    horizontal (x along the finger). A static accelerometer reads the reaction to gravity, +1 g
    along the local "up". Each sample draws:

    - hand orientation jitter, sigma ``orientation_sigma_deg`` per axis (operators never hold
      the hand exactly as in training; design choice 10 deg);
    - finger flexion jitter, sigma ``flex_sigma_deg`` per finger (design choice 8 deg);
    - hand motion acceleration, sigma ``motion_sigma_g`` per axis, common to all sensors
      (slow arm movement, about 0.05 g: design choice);
    - sensor noise, sigma ``noise_sigma_g`` per axis (MEMS accelerometers of the MMA7260 class
      used on such gloves: about 5 mg rms at 50 Hz bandwidth, Freescale MMA7260QT datasheet;
      0.01 g here).
    """

    orientation_sigma_deg: float = 10.0
    flex_sigma_deg: float = 8.0
    motion_sigma_g: float = 0.05
    noise_sigma_g: float = 0.01

    def sample(self, gesture: str, rng: np.random.Generator, timestamp_s: float = 0.0
               ) -> GloveFrame:
        """One reading of ``gesture`` (one of GESTURES)."""
        if gesture not in GESTURE_SHAPES:
            raise ConfigError(f"unknown gesture {gesture!r}; choose one of {', '.join(GESTURES)}")
        (roll, pitch), flex = GESTURE_SHAPES[gesture]
        jit = rng.normal(0.0, np.deg2rad(self.orientation_sigma_deg), 3)
        R_hand = _rotation(np.deg2rad(roll) + jit[0], np.deg2rad(pitch) + jit[1], jit[2])
        up_world = np.array([0.0, 0.0, -1.0])  # sensor z points along gravity when horizontal
        accel = np.empty((N_SENSORS, 3))
        for i in range(N_SENSORS):
            R = R_hand
            if i < 5:
                f = np.deg2rad(flex[i] + rng.normal(0.0, self.flex_sigma_deg))
                R = R_hand @ _rotation(0.0, f, 0.0)  # flexion about the lateral axis
            accel[i] = R.T @ up_world
        accel += rng.normal(0.0, self.motion_sigma_g, 3)
        accel += rng.normal(0.0, self.noise_sigma_g, accel.shape)
        return GloveFrame(timestamp_s, accel)

    def dataset(self, n_per_gesture: int, rng: np.random.Generator
                ) -> tuple[FloatArray, list[str]]:
        """Features (4 n, 18) and labels of ``n_per_gesture`` samples of every gesture."""
        X, y = [], []
        for g in GESTURES:
            for _ in range(n_per_gesture):
                X.append(self.sample(g, rng).features)
                y.append(g)
        return np.array(X), y


# --------------------------------------------------------------------------- classifier


@dataclass(frozen=True)
class GestureClassifier:
    """Gaussian class-conditional model with a shared covariance (LDA).

    means: (k, 18); cov: (18, 18) pooled covariance, shrunk toward its diagonal by
    ``shrinkage`` (20 samples per class are few for 18 dimensions); labels: k gesture names.
    Equal priors.
    """

    labels: tuple[str, ...]
    means: FloatArray
    cov: FloatArray
    shrinkage: float = 0.1

    @classmethod
    def fit(cls, X: FloatArray, y: list[str] | tuple[str, ...], shrinkage: float = 0.1
            ) -> GestureClassifier:
        """Train from features X (n, 18) and labels y (n,)."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[0] != len(y):
            raise ConfigError(f"X must be (n, d) with n = len(y); got {X.shape}, {len(y)}")
        if not 0.0 <= shrinkage <= 1.0:
            raise ConfigError(f"shrinkage must be in [0, 1], got {shrinkage}")
        labels = tuple(sorted(set(y)))
        if len(labels) < 2:
            raise ConfigError("need at least two gestures to train")
        y_arr = np.asarray(y)
        means = np.array([X[y_arr == g].mean(axis=0) for g in labels])
        resid = X - means[np.searchsorted(labels, y_arr)]
        dof = max(X.shape[0] - len(labels), 1)
        S = resid.T @ resid / dof
        S = (1.0 - shrinkage) * S + shrinkage * np.diag(np.diag(S))
        S += 1e-9 * np.eye(S.shape[0])
        return cls(labels, means, S, shrinkage)

    def _mahalanobis2(self, X: FloatArray) -> FloatArray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        L = np.linalg.cholesky(self.cov)
        d = X[:, None, :] - self.means[None, :, :]  # (n, k, d)
        z = np.linalg.solve(L, d.reshape(-1, d.shape[-1]).T).T.reshape(d.shape)
        return np.sum(z * z, axis=-1)  # (n, k)

    def predict_proba(self, X: FloatArray) -> FloatArray:
        """Posterior (n, k) of each gesture (columns in ``labels`` order)."""
        logp = -0.5 * self._mahalanobis2(X)
        logp -= logp.max(axis=1, keepdims=True)
        p = np.exp(logp)
        return p / p.sum(axis=1, keepdims=True)

    def predict(self, X: FloatArray) -> list[str]:
        """Most probable gesture of each row of X (n, 18)."""
        return [self.labels[i] for i in np.argmax(self.predict_proba(X), axis=1)]

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary (format "cograsp.glove.lda", version 1)."""
        return {"format": "cograsp.glove.lda", "version": 1, "labels": list(self.labels),
                "means": self.means.tolist(), "cov": self.cov.tolist(),
                "shrinkage": self.shrinkage}

    def save(self, path: str | Path) -> None:
        """Write the model as JSON."""
        Path(path).write_text(json.dumps(self.to_dict()))

    @classmethod
    def load(cls, path: str | Path) -> GestureClassifier:
        """Read a model written by :meth:`save`; a wrong file raises ConfigError."""
        try:
            d = json.loads(Path(path).read_text())
            if d.get("format") != "cograsp.glove.lda" or d.get("version") != 1:
                raise ConfigError(f"{path}: not a cograsp glove model (format/version)")
            means, cov = np.array(d["means"], dtype=float), np.array(d["cov"], dtype=float)
            labels = tuple(str(s) for s in d["labels"])
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ConfigError(f"cannot read glove model {path}: {exc}") from exc
        if means.shape != (len(labels), cov.shape[0]) or cov.shape[0] != cov.shape[1]:
            raise ConfigError(f"{path}: inconsistent shapes {means.shape}, {cov.shape}")
        return cls(labels, means, cov, float(d.get("shrinkage", 0.0)))


@dataclass(frozen=True)
class ProbabilityFilter:
    """Recognises a gesture only if its posterior exceeds ``threshold`` and the frame is not
    an outlier to every gesture; otherwise says NO_GESTURE ("none")."""

    model: GestureClassifier
    threshold: float = PROBABILITY_THRESHOLD
    outlier_quantile: float = OUTLIER_QUANTILE

    def __post_init__(self) -> None:
        if not 0.0 < self.threshold < 1.0:
            raise ConfigError(f"threshold must be in (0, 1), got {self.threshold}")

    def recognise(self, frame: GloveFrame | FloatArray) -> str:
        """The gesture of one frame (or an (18,) feature vector), or "none"."""
        x = frame.features if isinstance(frame, GloveFrame) else np.asarray(frame, dtype=float)
        d2 = self.model._mahalanobis2(x)[0]
        if d2.min() > chi2.ppf(self.outlier_quantile, x.size):
            return NO_GESTURE
        p = self.model.predict_proba(x)[0]
        i = int(np.argmax(p))
        return self.model.labels[i] if p[i] > self.threshold else NO_GESTURE


# --------------------------------------------------------------------------- wire format

MAGIC: Final = b"CGGL"
VERSION: Final = 1
TYPE_GLOVE: Final = 1
_HEADER = struct.Struct(">4sBBH")
_PAYLOAD = struct.Struct(">d18f")
_CRC = struct.Struct(">I")
MAX_PAYLOAD: Final = 1024
"""Largest payload [bytes] a receiver accepts before calling a frame oversized."""


def encode_frame(frame: GloveFrame) -> bytes:
    """The bytes of one glove frame on the wire (see the module docstring)."""
    payload = _PAYLOAD.pack(frame.timestamp_s, *frame.features.astype(np.float32).tolist())
    head = _HEADER.pack(MAGIC, VERSION, TYPE_GLOVE, len(payload))
    return head + payload + _CRC.pack(zlib.crc32(head + payload))


def _check_header(buf: bytes | bytearray) -> int:
    """Payload length of a header; raises InvalidMessage if it is not a valid header."""
    magic, version, mtype, n = _HEADER.unpack_from(buf)
    if magic != MAGIC:
        raise InvalidMessage(f"bad magic {bytes(magic)!r}, expected {MAGIC!r}")
    if version != VERSION:
        raise InvalidMessage(f"unsupported version {version}; this receiver speaks {VERSION}")
    if mtype != TYPE_GLOVE:
        raise InvalidMessage(f"unknown message type {mtype}; expected {TYPE_GLOVE}")
    if n > MAX_PAYLOAD:
        raise InvalidMessage(f"oversized frame: payload {n} bytes > {MAX_PAYLOAD}")
    if n != _PAYLOAD.size:
        raise InvalidMessage(f"payload length {n}, expected {_PAYLOAD.size} for a glove frame")
    return int(n)


def decode_frame(data: bytes) -> GloveFrame:
    """Parse exactly one frame; raises InvalidMessage saying what is wrong."""
    if len(data) < _HEADER.size + _CRC.size:
        raise InvalidMessage(f"frame too short: {len(data)} bytes")
    n = _check_header(data)
    if len(data) != _HEADER.size + n + _CRC.size:
        raise InvalidMessage(f"frame is {len(data)} bytes, header says {_HEADER.size + n + 4}")
    body = data[: _HEADER.size + n]
    (crc,) = _CRC.unpack_from(data, _HEADER.size + n)
    if crc != zlib.crc32(body):
        raise InvalidMessage("CRC mismatch: the frame is corrupted")
    values = _PAYLOAD.unpack_from(data, _HEADER.size)
    return GloveFrame(values[0], np.array(values[1:], dtype=float).reshape(N_SENSORS, 3))


@dataclass
class FrameDecoder:
    """Incremental decoder of a byte stream: :meth:`feed` returns the complete valid frames.

    Rejected frames are logged (warning) and their reasons kept in ``rejected``; after a
    rejection the decoder skips one byte and resynchronises on the next magic.
    """

    rejected: list[str] = field(default_factory=list)
    _buf: bytearray = field(default_factory=bytearray, repr=False)

    def feed(self, data: bytes) -> list[GloveFrame]:
        """Append received bytes; return the frames completed by them."""
        self._buf += data
        out: list[GloveFrame] = []
        while True:
            k = self._buf.find(MAGIC)
            if k < 0:  # keep a possible partial magic at the end
                junk = len(self._buf) - (len(MAGIC) - 1)
                if junk > 0:
                    self._reject(f"{junk} bytes without a frame start")
                    del self._buf[:junk]
                return out
            if k > 0:
                self._reject(f"{k} bytes of junk before a frame start")
                del self._buf[:k]
            if len(self._buf) < _HEADER.size:
                return out
            try:
                n = _check_header(self._buf)
            except InvalidMessage as exc:
                self._reject(str(exc))
                del self._buf[:1]
                continue
            total = _HEADER.size + n + _CRC.size
            if len(self._buf) < total:
                return out
            try:
                out.append(decode_frame(bytes(self._buf[:total])))
            except InvalidMessage as exc:
                self._reject(str(exc))
                del self._buf[:1]
                continue
            del self._buf[:total]

    def _reject(self, reason: str) -> None:
        self.rejected.append(reason)
        log.warning("glove stream: rejected input: %s", reason)


class GloveServer:
    """The robot side: listens on ``host:port`` (port 0 = any free port), accepts glove
    clients one at a time and queues their decoded frames. Use as a context manager."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0) -> None:
        self._sock = socket.create_server((host, port))
        self._sock.settimeout(0.2)
        self.address: tuple[str, int] = self._sock.getsockname()[:2]
        self.frames: queue.Queue[GloveFrame] = queue.Queue()
        self.decoder = FrameDecoder()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="glove-server", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self._sock.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            with conn:
                conn.settimeout(0.2)
                while not self._stop.is_set():
                    try:
                        data = conn.recv(4096)
                    except TimeoutError:
                        continue
                    except OSError:
                        break
                    if not data:
                        break
                    for f in self.decoder.feed(data):
                        self.frames.put(f)

    def read(self, timeout_s: float = 1.0) -> GloveFrame | None:
        """The next received frame, or None after ``timeout_s`` [s]."""
        try:
            return self.frames.get(timeout=timeout_s)
        except queue.Empty:
            return None

    def close(self) -> None:
        """Stop serving and release the port."""
        self._stop.set()
        self._sock.close()
        self._thread.join(timeout=2.0)

    def __enter__(self) -> GloveServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class GloveClient:
    """The glove side: connects to a :class:`GloveServer` and sends frames."""

    def __init__(self, address: tuple[str, int], timeout_s: float = 2.0) -> None:
        self._sock = socket.create_connection(address, timeout=timeout_s)

    def send(self, frame: GloveFrame) -> None:
        """Send one frame."""
        self._sock.sendall(encode_frame(frame))

    def send_raw(self, data: bytes) -> None:
        """Send bytes as they are (tests, other encoders)."""
        self._sock.sendall(data)

    def close(self) -> None:
        """Close the connection."""
        self._sock.close()

    def __enter__(self) -> GloveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
