"""Manifest loading: every entry resolved exactly, every bad manifest named by file, entry and key."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from hybridbalance.prototype.manifest import (
    ColumnSpec,
    EstimateSpec,
    IngestError,
    LogEntry,
    Manifest,
    load_manifest,
    parse_manifest,
)

TIME_PITCH = [{"field": "time", "unit": "s"}, {"field": "pitch", "unit": "deg"}]


def item(**over):
    return {"path": "a.log", "label": "a", "columns": TIME_PITCH, **over}


def error_of(data, path="m.yaml", root=None) -> str:
    with pytest.raises(IngestError) as exc:
        parse_manifest(data, path, root=root)
    return str(exc.value)


def test_full_entry_resolved_exactly(tmp_path):
    data = {
        "description": "two logs",
        "logs": [
            item(
                path="sub/a.log",
                label="a-1.x_y",
                source="lab log",
                delimiter=";",
                header=2,
                comment="%",
                columns=[
                    "ignore",
                    {"field": "pitch", "unit": "deg", "name": "angle"},
                    {"field": "time", "unit": "ms"},
                    {"field": "gyro_raw", "unit": {"unit": "counts", "scale": -0.5}},
                    {"field": "accel_raw", "unit": "g"},
                    {"field": "control", "unit": "device"},
                ],
                initial_tilt_deg=-90,
                on_error="quarantine",
                estimate={"method": "kalman", "gyro": "gyro_raw", "accel": "accel_raw", "time_constant_s": 100},
                notes="free text",
            ),
            item(path="/abs/b.log", label="b", header=True),
            item(label="c", header=False, estimate={"gyro": "pitch", "accel": "time"}),
        ],
    }
    # the estimate of "c" names fields that are not estimate inputs: the schema rejects it
    assert error_of(data) == (
        "m.yaml: logs[2] (label 'c'): key 'estimate/accel': 'time' is not one of "
        "['accel_raw', 'accel_raw_direction'] (and 1 more error(s))"
    )
    data["logs"].pop()
    m = parse_manifest(data, tmp_path / "m.yaml")
    mp = tmp_path / "m.yaml"
    assert m == Manifest(
        path=mp,
        root=tmp_path,
        logs=(
            LogEntry(
                path=tmp_path / "sub" / "a.log",
                label="a-1.x_y",
                n_columns=6,
                columns=(
                    ColumnSpec(1, "pitch", "deg", math.pi / 180.0, "theta"),
                    ColumnSpec(2, "time", "ms", 1e-3, "t"),
                    ColumnSpec(3, "gyro_raw", "counts", -0.5, "gyro_raw"),
                    ColumnSpec(4, "accel_raw", "g", 9.80665, "accel_raw"),
                    ColumnSpec(5, "control", "device", 1.0, "u_device"),
                ),
                delimiter=";",
                header_lines=2,
                comment="%",
                source="lab log",
                initial_tilt_deg=-90,
                on_error="quarantine",
                estimate=EstimateSpec("kalman", "gyro_raw", "accel_raw", 100, True),
                notes="free text",
                manifest=mp,
                index=0,
            ),
            LogEntry(
                path=Path("/abs/b.log"),
                label="b",
                n_columns=2,
                columns=(ColumnSpec(0, "time", "s", 1.0, "t"), ColumnSpec(1, "pitch", "deg", math.pi / 180.0, "theta")),
                header_lines=1,
                manifest=mp,
                index=1,
            ),
        ),
    )
    a, b = m.logs
    assert a.where == f"{mp}: logs[0] (label 'a-1.x_y')" and b.where == f"{mp}: logs[1] (label 'b')"
    assert a.column("time") == a.columns[1] and a.column("pitch_rate") is None
    # defaults of an entry that says nothing more than it must
    b, no_header = parse_manifest({"logs": [item(), item(label="b", header=False)]}, mp).logs
    assert no_header.header_lines == 0
    assert (b.delimiter, b.header_lines, b.comment, b.source, b.initial_tilt_deg, b.on_error, b.notes) == (
        "whitespace",
        0,
        None,
        "",
        None,
        "stop",
        "",
    )
    assert b.estimate is None
    est = (
        parse_manifest(
            {
                "logs": [
                    item(
                        columns=[
                            *TIME_PITCH,
                            {"field": "pitch_rate", "unit": "rad/s"},
                            {"field": "accel_raw_direction", "unit": "rad"},
                        ],
                        estimate={"gyro": "pitch_rate", "accel": "accel_raw_direction"},
                    )
                ]
            },
            mp,
        )
        .logs[0]
        .estimate
    )
    assert est == EstimateSpec("complementary", "pitch_rate", "accel_raw_direction", 0.5, True)


# every field with every unit it accepts, and the SI factor each unit means
UNITS = [
    ("time", "s", 1.0, "t"),
    ("time", "ms", 1e-3, "t"),
    ("time", "us", 1e-6, "t"),
    ("pitch", "rad", 1.0, "theta"),
    ("pitch", "deg", math.pi / 180.0, "theta"),
    ("pitch_rate", "rad/s", 1.0, "thetadot"),
    ("pitch_rate", "deg/s", math.pi / 180.0, "thetadot"),
    ("wheel_speed", "rad/s", 1.0, "wheel_speed"),
    ("wheel_speed", "deg/s", math.pi / 180.0, "wheel_speed"),
    ("wheel_speed", "rpm", 2.0 * math.pi / 60.0, "wheel_speed"),
    ("wheel_speed", "device", 1.0, "wheel_speed_device"),
    ("wheel_acc", "rad/s^2", 1.0, "wheel_acc"),
    ("wheel_acc", "deg/s^2", math.pi / 180.0, "wheel_acc"),
    ("wheel_acc", "device", 1.0, "wheel_acc_device"),
    ("wheel_angle", "rad", 1.0, "wheel_angle"),
    ("wheel_angle", "deg", math.pi / 180.0, "wheel_angle"),
    ("wheel_angle", "device", 1.0, "wheel_angle_device"),
    ("position", "m", 1.0, "position"),
    ("position", "mm", 1e-3, "position"),
    ("velocity", "m/s", 1.0, "velocity"),
    ("velocity", "mm/s", 1e-3, "velocity"),
    ("control", "N m", 1.0, "u"),
    ("control", "N*m", 1.0, "u"),
    ("control", "mN m", 1e-3, "u"),
    ("control", "device", 1.0, "u_device"),
    ("gyro_raw", "rad/s", 1.0, "gyro_raw"),
    ("gyro_raw", "deg/s", math.pi / 180.0, "gyro_raw"),
    ("accel_raw", "m/s^2", 1.0, "accel_raw"),
    ("accel_raw", "g", 9.80665, "accel_raw"),
    ("accel_raw", "mg", 9.80665e-3, "accel_raw"),
    ("accel_z_raw", "m/s^2", 1.0, "accel_z_raw"),
    ("accel_z_raw", "g", 9.80665, "accel_z_raw"),
    ("accel_z_raw", "mg", 9.80665e-3, "accel_z_raw"),
    ("accel_raw_direction", "rad", 1.0, "accel_raw_direction"),
    ("accel_raw_direction", "deg", math.pi / 180.0, "accel_raw_direction"),
]


def test_every_unit_of_every_field_and_its_si_factor():
    for field, unit, factor, column in UNITS:
        cols = [{"field": "time", "unit": "s"}, {"field": "pitch", "unit": "rad"}]
        cols = [c for c in cols if c["field"] != field] + [{"field": field, "unit": unit}]
        spec = parse_manifest({"logs": [item(columns=cols)]}, "m.yaml").logs[0].column(field)
        assert (spec.index, spec.unit, spec.factor, spec.column) == (len(cols) - 1, unit, factor, column), field


DEVICE = "['control', 'wheel_acc', 'wheel_angle', 'wheel_speed']"


@pytest.mark.parametrize(
    "field, expected",
    [
        ("time", "['ms', 's', 'us'], 'counts' with a scale"),
        ("pitch", "['deg', 'rad'], 'counts' with a scale"),
        ("pitch_rate", "['deg/s', 'rad/s'], 'counts' with a scale"),
        ("wheel_speed", "['deg/s', 'rad/s', 'rpm'], 'counts' with a scale, or 'device'"),
        ("wheel_acc", "['deg/s^2', 'rad/s^2'], 'counts' with a scale, or 'device'"),
        ("wheel_angle", "['deg', 'rad'], 'counts' with a scale, or 'device'"),
        ("position", "['m', 'mm'], 'counts' with a scale"),
        ("velocity", "['m/s', 'mm/s'], 'counts' with a scale"),
        ("control", "['N m', 'N*m', 'mN m'], 'counts' with a scale, or 'device'"),
        ("gyro_raw", "['deg/s', 'rad/s'], 'counts' with a scale"),
        ("accel_raw", "['g', 'm/s^2', 'mg'], 'counts' with a scale"),
        ("accel_z_raw", "['g', 'm/s^2', 'mg'], 'counts' with a scale"),
        ("accel_raw_direction", "['deg', 'rad'], 'counts' with a scale"),
    ],
)
def test_unknown_and_device_units_name_what_is_accepted(field, expected):
    other = {"field": "pitch" if field == "time" else "time", "unit": "rad" if field == "time" else "s"}
    for unit in ("RPM", "Rad", "fortnight"):
        msg = error_of({"logs": [item(columns=[other, {"field": field, "unit": unit}])]})
        assert msg == (
            f"m.yaml: logs[0] (label 'a'): key 'columns/1/unit': unknown unit {unit!r} for field {field!r}; "
            f"expected one of {expected}"
        )
    if not expected.endswith("'device'"):
        msg = error_of({"logs": [item(columns=[other, {"field": field, "unit": "device"}])]})
        assert msg == (
            f"m.yaml: logs[0] (label 'a'): key 'columns/1/unit': unit 'device' is not allowed for field {field!r} "
            f"(only for fields with no agreed scale: {DEVICE})"
        )


W = "m.yaml: logs[0] (label 'a')"
NO_PITCH = "no 'pitch' column and no 'estimate' section, so there is no pitch to compute recovery metrics on"


@pytest.mark.parametrize(
    "data, message",
    [
        # structural checks after the schema
        ({"logs": [item(), item()]}, "m.yaml: logs[1] (label 'a'): key 'label': duplicate label 'a'"),
        (
            {"logs": [item(columns=[*TIME_PITCH, "ignore", {"field": "pitch", "unit": "rad"}])]},
            f"{W}: key 'columns/3/field': field 'pitch' already mapped by column 1",
        ),
        (
            {"logs": [item(columns=[TIME_PITCH[0], {"field": "pitch"}])]},
            f"{W}: key 'columns/1/unit': missing unit for field 'pitch'",
        ),
        ({"logs": [item(columns=[TIME_PITCH[1]])]}, f"{W}: key 'columns': no column is mapped to 'time'"),
        ({"logs": [item(columns=[TIME_PITCH[0]])]}, f"{W}: key 'columns': {NO_PITCH}"),
        ({"logs": [item(columns=[TIME_PITCH[0], "ignore"])]}, f"{W}: key 'columns': {NO_PITCH}"),
        (
            {"logs": [item(estimate={"gyro": "gyro_raw", "accel": "accel_raw"})]},
            f"{W}: key 'estimate/gyro': field 'gyro_raw' is not among the columns",
        ),
        (
            {
                "logs": [
                    item(
                        columns=[*TIME_PITCH, {"field": "gyro_raw", "unit": "rad/s"}],
                        estimate={"gyro": "gyro_raw", "accel": "accel_raw"},
                    )
                ]
            },
            f"{W}: key 'estimate/accel': field 'accel_raw' is not among the columns",
        ),
        ({"logs": [item(delimiter=",,")]}, f"{W}: key 'delimiter': expected 'whitespace' or one character, got ',,'"),
        ({"logs": [item(delimiter="tab")]}, f"{W}: key 'delimiter': expected 'whitespace' or one character, got 'tab'"),
        # the schema, at the top level, in an entry and in a column
        ({}, "m.yaml: key '<top level>': 'logs' is a required property"),
        ({"logs": []}, "m.yaml: key 'logs': [] should be non-empty"),
        (
            {"logs": [item()], "colour": 1},
            "m.yaml: key '<top level>': Additional properties are not allowed ('colour' was unexpected)",
        ),
        ({"logs": [item()], "root": 1}, "m.yaml: key 'root': 1 is not of type 'string'"),
        ({"logs": ["a.log"]}, "m.yaml: logs[0] (label '?'): key '<top level>': 'a.log' is not of type 'object'"),
        (
            {"logs": [{"path": "a.log", "columns": TIME_PITCH}]},
            "m.yaml: logs[0] (label '?'): key '<top level>': 'label' is a required property",
        ),
        (
            {"logs": [item(colour="red")]},
            f"{W}: key '<top level>': Additional properties are not allowed ('colour' was unexpected)",
        ),
        ({"logs": [item(path="")]}, f"{W}: key 'path': '' should be non-empty"),
        (
            {"logs": [item(label="_a")]},
            "m.yaml: logs[0] (label '_a'): key 'label': '_a' does not match '^[A-Za-z0-9][A-Za-z0-9_.-]*$'",
        ),
        ({"logs": [item(on_error="ignore")]}, f"{W}: key 'on_error': 'ignore' is not one of ['stop', 'quarantine']"),
        ({"logs": [item(header=-1)]}, f"{W}: key 'header': -1 is not valid under any of the given schemas"),
        ({"logs": [item(comment="")]}, f"{W}: key 'comment': '' should be non-empty"),
        ({"logs": [item(delimiter="")]}, f"{W}: key 'delimiter': '' should be non-empty"),
        ({"logs": [item(columns=[])]}, f"{W}: key 'columns': [] should be non-empty"),
        (
            {"logs": [item(initial_tilt_deg=90.5)]},
            f"{W}: key 'initial_tilt_deg': 90.5 is greater than the maximum of 90",
        ),
        (
            {"logs": [item(initial_tilt_deg=-90.5)]},
            f"{W}: key 'initial_tilt_deg': -90.5 is less than the minimum of -90",
        ),
        (
            {"logs": [item(columns=[TIME_PITCH[0], {"field": "tilt", "unit": "deg"}])]},
            f"{W}: key 'columns/1': {{'field': 'tilt', 'unit': 'deg'}} is not valid under any of the given schemas",
        ),
        (
            {"logs": [item(columns=[TIME_PITCH[0], {"field": "pitch", "unit": {"unit": "count", "scale": 1}}])]},
            f"{W}: key 'columns/1': {{'field': 'pitch', 'unit': {{'unit': 'count', 'scale': 1}}}} is not valid under "
            "any of the given schemas",
        ),
        (
            {"logs": [item(estimate={"gyro": "gyro_raw", "accel": "accel_raw", "time_constant_s": 0})]},
            f"{W}: key 'estimate/time_constant_s': 0 is less than or equal to the minimum of 0",
        ),
        (
            {"logs": [item(estimate={"gyro": "gyro_raw", "accel": "accel_raw", "time_constant_s": 100.5})]},
            f"{W}: key 'estimate/time_constant_s': 100.5 is greater than the maximum of 100",
        ),
        (
            {"logs": [item(estimate={"gyro": "gyro_raw"})]},
            f"{W}: key 'estimate': 'accel' is a required property",
        ),
        # several errors: the first in path order is shown, the rest counted
        (
            {"logs": [item(on_error="x", header=-1), item(label="b", path="")], "colour": 1},
            "m.yaml: key '<top level>': Additional properties are not allowed ('colour' was unexpected) "
            "(and 3 more error(s))",
        ),
        (
            {"logs": [item(), item(label="b", on_error="x", header=-1)]},
            "m.yaml: logs[1] (label 'b'): key 'header': -1 is not valid under any of the given schemas "
            "(and 1 more error(s))",
        ),
    ],
)
def test_bad_manifest_names_file_entry_key_and_reason(data, message):
    assert error_of(data) == message


def test_schema_boundaries_are_accepted():
    for over in (
        {"initial_tilt_deg": 90},
        {"initial_tilt_deg": -90},
        {"header": 0},
        {"path": "a"},
        {"comment": "#"},
        {"delimiter": "\t"},
        {"label": "0"},
        {"notes": ""},
    ):
        parse_manifest({"logs": [item(**over)]}, "m.yaml")
    cols = [*TIME_PITCH, {"field": "gyro_raw", "unit": "rad/s"}, {"field": "accel_raw", "unit": "g"}]
    for tau in (1e-9, 100):
        e = parse_manifest(
            {"logs": [item(columns=cols, estimate={"gyro": "gyro_raw", "accel": "accel_raw", "time_constant_s": tau})]},
            "m.yaml",
        ).logs[0]
        assert e.estimate.time_constant_s == tau


def test_root_from_the_manifest_the_environment_or_the_caller(tmp_path, monkeypatch):
    monkeypatch.setenv("HB_LOGS", str(tmp_path / "env"))
    mp = tmp_path / "cfg" / "m.yaml"
    cases = [
        ({}, None, tmp_path / "cfg", tmp_path / "cfg" / "a.log"),
        ({"root": "data"}, None, tmp_path / "cfg" / "data", tmp_path / "cfg" / "data" / "a.log"),
        ({"root": "$HB_LOGS/x"}, None, tmp_path / "env" / "x", tmp_path / "env" / "x" / "a.log"),
        ({"root": str(tmp_path / "abs")}, None, tmp_path / "abs", tmp_path / "abs" / "a.log"),
        ({"root": "data"}, "elsewhere", Path("elsewhere"), Path("elsewhere") / "a.log"),
    ]
    for extra, root, root_dir, log in cases:
        m = parse_manifest({**extra, "logs": [item()]}, mp, root=root)
        assert (m.path, m.root, m.logs[0].path) == (mp, root_dir, log), extra
    m = parse_manifest({"logs": [item(path="$HB_LOGS/b.log"), item(label="b", path="${HB_LOGS}.log")]}, mp)
    assert [e.path for e in m.logs] == [tmp_path / "env" / "b.log", Path(str(tmp_path / "env") + ".log")]


def test_load_manifest_errors_and_root(tmp_path):
    mp = tmp_path / "m.yaml"
    with pytest.raises(IngestError) as exc:
        load_manifest(mp)
    assert str(exc.value) == f"{mp}: manifest not found"
    mp.mkdir()
    with pytest.raises(IngestError) as exc:
        load_manifest(mp)
    assert str(exc.value) == f"{mp}: manifest not found"
    mp.rmdir()
    mp.write_text("logs: [\n")
    with pytest.raises(IngestError) as exc:
        load_manifest(str(mp))
    assert str(exc.value).startswith(f"{mp}: not valid YAML: while parsing a flow node")
    assert isinstance(exc.value.__cause__, yaml.YAMLError)
    for text in ("", "- a\n", "logs\n"):
        mp.write_text(text)
        with pytest.raises(IngestError) as exc:
            load_manifest(mp)
        assert str(exc.value) == f"{mp}: key '<top level>': expected a mapping with a 'logs' list"
    mp.write_text(yaml.safe_dump({"root": "data", "logs": [item()]}))
    assert load_manifest(str(mp)).logs[0].path == tmp_path / "data" / "a.log"
    assert load_manifest(mp, root=tmp_path / "r").logs[0].path == tmp_path / "r" / "a.log"
    assert load_manifest(mp).path == mp
