"""The ``--format onnx`` export: the whole step as one ONNX graph (opset 17, IR version 8).

:func:`onnx_model` builds the graph of a :class:`~.policy.PolicySpec` in float32 or float64
with ``onnx.helper`` (no torch export involved); its nodes are those of :mod:`.runner`'s step,
batched over the first axis:

========== ====================== =============================================================
name       shape, type            meaning
========== ====================== =============================================================
inputs
obs        (B, N) float           the readings in SI units (layout in the metadata ``obs_names``)
scale      (N,) float             divisor of each reading; defaults to the run's scales (an
                                  initializer: feed it for ``obs_range="adaptive"``)
safe_command () float             command of a faulty step; defaults to the exported one
stack      (B, K*N) float         the last K normalized frames (zeros at reset); only for K > 1
outputs
command    (B,) float             the command (V or N), saturated to the command range
action     (B,) float             the normalized action in [-1, 1]
flags      (B,) int32             1 fault (non-finite reading: safe command), 2 a reading
                                  clipped, 4 the action clipped
stack_out  (B, K*N) float         the frames to feed as ``stack`` next step; only for K > 1
========== ====================== =============================================================

A recurrent policy (RecurrentPPO) has two more inputs ``h`` and ``c`` (B, H), its LSTM state
(zeros at reset), and two more outputs ``h_out`` and ``c_out`` to feed back next step; a faulty
row keeps its state (as the frame stack).

The model's ``metadata_props`` hold ``frictiongym.meta`` (the JSON metadata of the ``.npz``
format: layout, units, command range, flags) and ``frictiongym.provenance`` (run, commit,
scenario, hyperparameters). Needs the ``export`` extra (``pip install 'frictiongym[export]'``).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from frictiongym.envs.spaces import FREQUENCY_REF, OBS_BOUND

from .policy import PolicySpec

#: The ONNX opset of the exported graphs.
OPSET = 17
#: The IR version written (onnxruntime >= 1.14 reads it).
IR_VERSION = 8

_ACT_OPS = {"tanh": "Tanh", "relu": "Relu", "sigmoid": "Sigmoid", "elu": "Elu", "leaky_relu": "LeakyRelu"}


def _onnx() -> Any:
    try:
        import onnx
    except ImportError as exc:
        raise ValueError(f"--format onnx needs the onnx package (pip install 'frictiongym[export]'): {exc}") from None
    return onnx


def onnx_model(spec: PolicySpec, dtype: Any = np.float32) -> Any:
    """The ``onnx.ModelProto`` of ``spec`` computing in ``dtype`` (float32 or float64)."""
    onnx = _onnx()
    from onnx import TensorProto, helper, numpy_helper

    dt = np.dtype(dtype)
    if dt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"the ONNX export computes in float32 or float64, got {dt}")
    elem = TensorProto.FLOAT if dt == np.float32 else TensorProto.DOUBLE
    n, k = spec.n_obs, spec.frame_stack
    inits: list[Any] = []
    nodes: list[Any] = []

    def const(name: str, value: Any, kind: Any = None) -> str:
        inits.append(numpy_helper.from_array(np.asarray(value, dtype=kind or dt), name))
        return name

    def node(op: str, inputs: list[str], output: str, **attrs: Any) -> str:
        nodes.append(helper.make_node(op, inputs, [output], name=output, **attrs))
        return output

    scale = const("scale", spec.scale)
    safe = const("safe_command", spec.safe_command)
    x = "obs"
    if spec.log_entry.any():
        logged = node("Log", [node("Div", ["obs", const("log_ref", FREQUENCY_REF)], "obs_over_ref")], "log_obs")
        x = node("Where", [const("log_entry", spec.log_entry, np.bool_), logged, "obs"], "obs_log")
    y = node("Div", [x, scale], "scaled")
    bad = node("Or", [node("IsNaN", [y], "scaled_nan"), node("IsInf", [y], "scaled_inf")], "scaled_bad")
    any_bad = node("ReduceMax", [node("Cast", [bad], "scaled_bad_f", to=elem)], "fault_f", axes=[1], keepdims=0)
    half = const("half", 0.5)
    fault_in = node("Greater", [any_bad, half], "fault_in")
    bound = const("bound", OBS_BOUND)
    over = node("Greater", [node("Abs", [y], "scaled_abs"), bound], "over")
    any_over = node("ReduceMax", [node("Cast", [over], "over_f", to=elem)], "clipped_f", axes=[1], keepdims=0)
    clipped = node("Greater", [any_over, half], "clipped")
    yc = node("Clip", [y, const("neg_bound", -OBS_BOUND), bound], "scaled_clipped")
    z = node(
        "Div", [node("Sub", [yc, const("obs_mean", spec.obs_mean)], "centred"), const("obs_std", spec.obs_std)], "z"
    )
    if spec.obs_clip is not None:
        z = node("Clip", [z, const("neg_clip", -spec.obs_clip), const("clip", spec.obs_clip)], "z_clipped")
    inputs = [
        helper.make_tensor_value_info("obs", elem, ["batch", n]),
        helper.make_tensor_value_info("scale", elem, [n]),
        helper.make_tensor_value_info("safe_command", elem, []),
    ]
    if k > 1:
        older = node(
            "Slice",
            [
                "stack",
                const("slice_start", [n], np.int64),
                const("slice_end", [k * n], np.int64),
                const("slice_axis", [1], np.int64),
            ],
            "older",
        )
        h = node("Concat", [older, z], "frames", axis=1)
        inputs.append(helper.make_tensor_value_info("stack", elem, ["batch", k * n]))
    else:
        h = z
    frames = h
    if spec.lstm is not None:
        lstm, hid = spec.lstm, spec.lstm.hidden
        inputs += [
            helper.make_tensor_value_info("h", elem, ["batch", hid]),
            helper.make_tensor_value_info("c", elem, ["batch", hid]),
        ]
        gx = node(
            "Gemm",
            [frames, const("lstm_wih", lstm.weight_ih), const("lstm_b", lstm.bias_ih + lstm.bias_hh)],
            "gates_x",
            transB=1,
        )
        gates = node("Add", [gx, node("MatMul", ["h", const("lstm_whh_t", lstm.weight_hh.T)], "gates_h")], "gates")
        parts = ["gate_i", "gate_f", "gate_g", "gate_o"]
        nodes.append(
            helper.make_node(
                "Split", [gates, const("lstm_split", [hid] * 4, np.int64)], parts, name="gates_split", axis=1
            )
        )
        c_new = node(
            "Add",
            [
                node("Mul", [node("Sigmoid", ["gate_f"], "sig_f"), "c"], "fc"),
                node("Mul", [node("Sigmoid", ["gate_i"], "sig_i"), node("Tanh", ["gate_g"], "tanh_g")], "ig"),
            ],
            "c_new",
        )
        h = node("Mul", [node("Sigmoid", ["gate_o"], "sig_o"), node("Tanh", [c_new], "tanh_c")], "h_new")
    for i, d in enumerate(spec.layers):
        h = node("Gemm", [h, const(f"w{i}", d.weight), const(f"b{i}", d.bias)], f"dense{i}", transB=1)
        if d.activation in ("elu", "leaky_relu"):
            h = node(_ACT_OPS[d.activation], [h], f"act{i}", alpha=float(d.alpha))
        elif d.activation != "identity":
            h = node(_ACT_OPS[d.activation], [h], f"act{i}")
    a = node("Reshape", [h, const("flat", [-1], np.int64)], "action_raw")
    a_bad = node("Or", [node("IsNaN", [a], "action_nan"), node("IsInf", [a], "action_inf")], "action_bad")
    fault = node("Or", [fault_in, a_bad], "fault")
    one = const("one", 1.0)
    saturated = node(
        "Or",
        [node("Greater", [a, one], "above"), node("Less", [a, const("minus_one", -1.0)], "below")],
        "saturated",
    )
    ac = node("Clip", [a, "minus_one", one], "action_clipped")
    u_min, u_max = const("u_min", spec.u_min), const("u_max", spec.u_max)
    span = const("u_span", spec.u_max - spec.u_min)
    u = node(
        "Add",
        [u_min, node("Mul", [node("Mul", [half, node("Add", [ac, one], "a_plus_one")], "half_a"), span], "du")],
        "u",
    )
    u = node("Clip", [u, u_min, u_max], "u_saturated")
    node("Where", [fault, safe, u], "command")
    safe_action = node(
        "Sub",
        [
            node(
                "Div",
                [node("Mul", [const("two", 2.0), node("Sub", [safe, u_min], "safe_du")], "safe_2du"), span],
                "safe_q",
            ),
            one,
        ],
        "safe_action",
    )
    node("Where", [fault, safe_action, ac], "action")
    i32 = TensorProto.INT32
    bits = node(
        "Add",
        [
            node(
                "Mul", [node("Cast", [clipped], "clipped_i", to=i32), const("bit_clipped", 2, np.int32)], "clipped_bit"
            ),
            node(
                "Mul",
                [node("Cast", [saturated], "saturated_i", to=i32), const("bit_saturated", 4, np.int32)],
                "sat_bit",
            ),
        ],
        "bits",
    )
    node("Where", [fault, const("bit_fault", 1, np.int32), bits], "flags")
    outputs = [
        helper.make_tensor_value_info("command", elem, ["batch"]),
        helper.make_tensor_value_info("action", elem, ["batch"]),
        helper.make_tensor_value_info("flags", i32, ["batch"]),
    ]
    if k > 1 or spec.lstm is not None:
        keep = node("Unsqueeze", [fault, const("axis1", [1], np.int64)], "fault_col")
    if k > 1:
        node("Where", [keep, "stack", frames], "stack_out")
        outputs.append(helper.make_tensor_value_info("stack_out", elem, ["batch", k * n]))
    if spec.lstm is not None:
        node("Where", [keep, "h", "h_new"], "h_out")
        node("Where", [keep, "c", "c_new"], "c_out")
        outputs += [
            helper.make_tensor_value_info("h_out", elem, ["batch", spec.lstm.hidden]),
            helper.make_tensor_value_info("c_out", elem, ["batch", spec.lstm.hidden]),
        ]
    graph = helper.make_graph(nodes, "frictiongym_policy", inputs, outputs, initializer=inits)
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", OPSET)],
        producer_name="frictiongym",
        doc_string="frictiongym policy: the rig's readings (SI) to the actuator command; see frictiongym.meta",
    )
    model.ir_version = IR_VERSION
    meta = {**spec.meta(), "opset": OPSET, "dtype": dt.name}
    helper.set_model_props(
        model,
        {
            "frictiongym.meta": json.dumps(meta, default=str),
            "frictiongym.provenance": json.dumps(spec.metadata, default=str),
        },
    )
    onnx.checker.check_model(model)
    return model


class OnnxPolicy:
    """An exported ONNX policy in onnxruntime with its frame stack: ``step(readings) -> (command, flags)``
    as :class:`~.runner.NumpyPolicy` (``batch`` rows stepped together)."""

    def __init__(self, path: Any, batch: int = 1) -> None:
        try:
            import onnxruntime as ort
        except ImportError as exc:
            raise ValueError(
                f"running an ONNX policy needs onnxruntime (pip install 'frictiongym[export]'): {exc}"
            ) from None
        options = ort.SessionOptions()
        options.log_severity_level = 3  # the overridable initializers (scale, safe_command) are meant
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        self.session = ort.InferenceSession(str(path), sess_options=options, providers=["CPUExecutionProvider"])
        props = self.session.get_modelmeta().custom_metadata_map
        self.meta = json.loads(props["frictiongym.meta"])
        self.dtype = np.dtype(self.meta["dtype"])
        self.n_obs = len(self.meta["obs_names"])
        self.n_stack = int(self.meta["frame_stack"])
        self.batch = batch
        self.feeds: dict[str, np.ndarray] = {}
        self.outputs = [o.name for o in self.session.get_outputs()]
        self.stack = np.zeros((batch, self.n_stack * self.n_obs), self.dtype)
        self.hidden = int(self.meta.get("lstm_hidden") or 0)
        self.h = np.zeros((batch, self.hidden), self.dtype)
        self.c = np.zeros((batch, self.hidden), self.dtype)
        self.action = np.zeros(batch, self.dtype)

    def reset(self, rows: Any = None) -> None:
        """Zero the frame stack (all rows, or the boolean mask / indices ``rows``)."""
        sel = slice(None) if rows is None else rows
        self.stack[sel] = 0.0
        self.h[sel] = 0.0
        self.c[sel] = 0.0

    def set_scale(self, scale: Any) -> None:
        """Feed ``scale`` (the divisors, e.g. the adaptive ones of the rig's tone) from now on."""
        self.feeds["scale"] = np.asarray(scale, dtype=self.dtype)

    def step(self, readings: Any) -> tuple[Any, Any]:
        r = np.asarray(readings, dtype=self.dtype)
        single = r.ndim == 1
        feeds = {"obs": r.reshape(self.batch, self.n_obs), **self.feeds}
        if self.n_stack > 1:
            feeds["stack"] = self.stack
        if self.hidden:
            feeds["h"], feeds["c"] = self.h, self.c
        out = dict(zip(self.outputs, self.session.run(self.outputs, feeds), strict=True))
        command, self.action, flags = out["command"], out["action"], out["flags"]
        if self.n_stack > 1:
            self.stack = out["stack_out"]
        if self.hidden:
            self.h, self.c = out["h_out"], out["c_out"]
        return (command[0], int(flags[0])) if single else (command, flags)


__all__ = ["IR_VERSION", "OPSET", "OnnxPolicy", "onnx_model"]
