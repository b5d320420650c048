#!/usr/bin/python3
"""Writes the libFuzzer dictionaries fuzz/dict/<harness>.dict: the keys of the shipped YAML
files (config/), the keys of a trajectory file and of the shipped model's safetensors header,
plus syntax and number tokens. Run from anywhere after a change of the shipped files:
    /usr/bin/python3 fuzz/tools/make_dicts.py TRAJECTORY.json   (a file of talon plan, for its keys)
"""
import json
import re
import struct
import sys
from pathlib import Path

repo = Path(__file__).resolve().parents[2]
out = repo / "fuzz" / "dict"

YAML_SYNTAX = [": ", "- ", "\n", "\n  ", "[", "]", "{", "}", ", ", "#", "~", "null", "true",
               "false", ".inf", "-.inf", ".nan", "1e308", "-1e308", "1e-320", "0", "-1",
               "2147483648", "-2147483649", "18446744073709551616", "0x10", "&a ", "*a",
               "!!str ", "!!float ", "<<: ", "---", "...", "'", "\"", "|", ">"]
NUMBER_TOKENS = ["0", "1", "-", "+", ".", ",", "e", "E", "e-", "e+", " ", "\t", "0x", "inf",
                 "nan", "1e308", "1e309", "-0", "00", "9223372036854775807",
                 "9223372036854775808", "-9223372036854775808", "18446744073709551615",
                 "18446744073709551616"]


def quote(token):
    b = token.encode("latin-1")
    return '"' + "".join(chr(c) if 32 <= c < 127 and chr(c) not in '"\\' else "\\x%02x" % c
                         for c in b) + '"'


def yaml_keys(paths):
    keys = set()
    for p in paths:
        for line in p.read_text().splitlines():
            m = re.match(r"^\s*(?:-\s+)?([A-Za-z_][A-Za-z0-9_]*)\s*:", line)
            if m:
                keys.add(m.group(1))
    return sorted(keys)


def write(name, tokens, comment):
    seen, lines = set(), ["# " + comment, "# written by fuzz/tools/make_dicts.py"]
    for t in tokens:
        if t not in seen:
            seen.add(t)
            lines.append(quote(t))
    (out / (name + ".dict")).write_text("\n".join(lines) + "\n")


def yaml_dict(name, files):
    keys = yaml_keys(files)
    write(name, [k + ": " for k in keys] + keys + YAML_SYNTAX,
          "keys of " + ", ".join(str(f.relative_to(repo)) for f in files))


def main():
    out.mkdir(parents=True, exist_ok=True)
    config = repo / "config"
    yaml_dict("scene_yaml", sorted((config / "scenes").glob("*.yaml")))
    yaml_dict("robot_yaml", [config / "robot.yaml"])
    yaml_dict("optimizer_yaml", [config / "optimizer.yaml"])
    yaml_dict("sim_yaml", [config / "sim.yaml"])
    yaml_dict("heuristic_yaml", [config / "heuristic.yaml"])
    yaml_dict("evolution_yaml", sorted(config.glob("evolution*.yaml")))

    json_syntax = ["{", "}", "[", "]", ":", ",", "\"", "null", "true", "false", "-1", "0",
                   "1e308", "-1e308", "1e-320", "NaN", "Infinity", "\\u0000", "\"format\"",
                   "\"talon-trajectory\"", "\"version\""]
    traj_keys = set(["format", "version", "condition", "z", "samples", "rate_hz"])
    if len(sys.argv) > 1:
        traj_keys |= set(re.findall(r'"([A-Za-z_][A-Za-z0-9_]*)"\s*:',
                                    Path(sys.argv[1]).read_text()))
    write("trajectory_json", ['"%s":' % k for k in sorted(traj_keys)] + json_syntax,
          "keys of a talon trajectory file")

    model = repo / "models" / "prior-offline.safetensors"
    with model.open("rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
    st_keys = set(header) | set(header.get("__metadata__", {}))
    st_tokens = ['"%s":' % k for k in sorted(st_keys)]
    st_tokens += ['"dtype":', '"shape":', '"data_offsets":', '"F64"', '"F32"', '"F16"',
                  '"I64"', '"BF16"', '"__metadata__":', "{}", "[]", "[0,0]", "-1",
                  "18446744073709551615", "\x00\x00\x00\x00\x00\x00\x00\x00",
                  "\xff\xff\xff\xff\xff\xff\xff\xff", '"talon-prior-1"', '"relu"',
                  '"checksum":', '"6-4-36"', '"30"', '"-30"', '"abc"']
    write("safetensors", st_tokens, "keys of the shipped model's safetensors header")
    write("prior", st_tokens, "keys of the shipped model's safetensors header")

    write("dataset_h5", ["talon-dataset fnv1a64:", "\x89HDF\r\n\x1a\n", "TREE", "HEAP", "SNOD", "OHDR", "OCHK", "FRHP",
                         "FSHD", "BTHD", "GCOL", "c", "z0", "u_star", "J", "iterations",
                         "seed", "command", "tau_J", "checksum", "data_hash",
                         "\x00\x00\x00\x00\x00\x00\x00\x00",
                         "\xff\xff\xff\xff\xff\xff\xff\xff"],
          "HDF5 signatures and the dataset's names")
    critic = repo / "models" / "critic.safetensors"
    with critic.open("rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
    meta = header.get("__metadata__", {})
    critic_tokens = ['"%s":' % k for k in sorted(set(meta))]
    critic_tokens += ['"%s"' % meta[k] for k in sorted(meta) if len(meta[k]) <= 24]
    critic_tokens += sorted({'"%s":' % re.sub(r"\.\d+\.", ".0.", k) for k in header})
    critic_tokens += ['"dtype":', '"shape":', '"data_offsets":', '"F64"', '"talon-critic-1"',
                      '"members.1.layers.2.norm_weight":', "[0]", "[3]", "-1e308", "1e-300"]
    write("critic", critic_tokens, "keys of the shipped critic's safetensors header")
    outcome_keys = ["contact", "lift", "complete", "failure", "detail", "trajectory", "seed",
                    "scene", "tracking_rmse_m", "none", "no_lift", "robot_collision"]
    write("outcome_json", ['"%s":' % k for k in outcome_keys] + json_syntax,
          "keys of a talon outcome file")
    header_line = ("t,p_ref_x,p_ref_y,p_ref_z,p_x,p_y,p_z,ee_ref_x,ee_ref_y,ee_ref_z,ee_x,ee_y,"
                   "ee_z,object_x,object_y,object_z,joint0,joint1,joint2,tilt_deg,thrust_n,"
                   "gripper_m,finger_contacts,qw,qx,qy,qz")
    write("rollout_csv", NUMBER_TOKENS + ["\n", "\r\n", ",,", header_line] + header_line.split(","),
          "rollout log (CSV) columns and number syntax")
    write("cli_numbers", NUMBER_TOKENS, "number syntax")
    write("rollout_list", NUMBER_TOKENS + ["#", "\n", "traj.json", ".outcome.json", "/", ".."],
          "rollout list syntax: 'trajectory [seed [outcome]]'")


if __name__ == "__main__":
    main()
