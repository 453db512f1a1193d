"""AcceleGlove model, classifier, probability filter and TCP stream (thesis 2.1.2)."""

from __future__ import annotations

import logging
import struct
from pathlib import Path

import numpy as np
import pytest

from cograsp.errors import InvalidMessage
from cograsp.operator.glove import (
    GESTURES,
    MAX_PAYLOAD,
    NO_GESTURE,
    SAMPLES_PER_GESTURE,
    GestureClassifier,
    GloveClient,
    GloveFrame,
    GloveServer,
    GloveSignalModel,
    ProbabilityFilter,
    decode_frame,
    encode_frame,
)


@pytest.fixture(scope="module")
def model() -> GestureClassifier:
    X, y = GloveSignalModel().dataset(SAMPLES_PER_GESTURE, np.random.default_rng(0))
    return GestureClassifier.fit(X, y)


def test_save_load_round_trip(model: GestureClassifier, tmp_path: Path) -> None:
    """A saved and reloaded model gives the same posteriors."""
    X, _ = GloveSignalModel().dataset(5, np.random.default_rng(1))
    model.save(tmp_path / "glove.json")
    loaded = GestureClassifier.load(tmp_path / "glove.json")
    np.testing.assert_allclose(loaded.predict_proba(X), model.predict_proba(X), atol=1e-12)


def test_held_out_accuracy(model: GestureClassifier) -> None:
    """Trained on 20 samples per gesture, the model is >= 95 % right on 200 new ones each."""
    X, y = GloveSignalModel().dataset(200, np.random.default_rng(2))
    acc = np.mean(np.array(model.predict(X)) == np.array(y))
    assert acc >= 0.95, acc


def test_filter_recognises_clear_gestures(model: GestureClassifier) -> None:
    """Clear gestures pass the probability filter as themselves."""
    f = ProbabilityFilter(model)
    rng = np.random.default_rng(3)
    for g in GESTURES:
        assert f.recognise(GloveSignalModel().sample(g, rng)) == g


def test_below_threshold_says_none(model: GestureClassifier) -> None:
    """A frame half-way between open and closed is below the threshold: "none"."""
    i, j = model.labels.index("open"), model.labels.index("closed")
    x = 0.5 * (model.means[i] + model.means[j])
    assert ProbabilityFilter(model).recognise(x) == NO_GESTURE


def test_outlier_says_none(model: GestureClassifier) -> None:
    """A reading far from every gesture (glove dropped: 3 g everywhere) is "none"."""
    assert ProbabilityFilter(model).recognise(np.full(18, 3.0)) == NO_GESTURE


def test_frame_round_trip() -> None:
    """encode then decode gives the frame back (float32 accelerations)."""
    f = GloveFrame(12.5, np.arange(18.0).reshape(6, 3) / 10.0)
    g = decode_frame(encode_frame(f))
    assert g.timestamp_s == f.timestamp_s
    np.testing.assert_allclose(g.accel_g, f.accel_g, atol=1e-6)


def test_corrupted_frame_raises() -> None:
    """A flipped payload byte fails the CRC with InvalidMessage."""
    data = bytearray(encode_frame(GloveFrame(1.0, np.zeros((6, 3)))))
    data[20] ^= 0xFF
    with pytest.raises(InvalidMessage, match="CRC"):
        decode_frame(bytes(data))


def test_tcp_stream_rejects_bad_frames_and_goes_on(caplog: pytest.LogCaptureFixture) -> None:
    """Over loopback, a malformed and an oversized frame are logged and skipped; good frames
    before and after arrive in order."""
    rng = np.random.default_rng(4)
    good = [GloveSignalModel().sample("open", rng, timestamp_s=float(k)) for k in range(3)]
    malformed = bytearray(encode_frame(good[0]))
    malformed[30] ^= 0x55
    oversized = b"CGGL" + struct.pack(">BBH", 1, 1, MAX_PAYLOAD + 100) + bytes(MAX_PAYLOAD + 104)
    with caplog.at_level(logging.WARNING, logger="cograsp.operator.glove"):
        with GloveServer() as server, GloveClient(server.address) as client:
            client.send(good[0])
            client.send_raw(bytes(malformed))
            client.send(good[1])
            client.send_raw(oversized)
            client.send(good[2])
            got = [server.read(timeout_s=2.0) for _ in range(3)]
    assert [f.timestamp_s for f in got if f is not None] == [0.0, 1.0, 2.0]
    text = caplog.text
    assert "CRC mismatch" in text and "oversized" in text
