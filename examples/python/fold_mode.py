#!/usr/bin/env python3
"""Folds a sheet along one of its modes on a modalfold server and saves every step as an
OBJ file (step_001.obj, ...), printing each step as it streams in.

  fold_mode.py --server 127.0.0.1:50051 examples/scenes/square20x20.json --mode 6 \
      --max-fold-angle 90 --steps 10 --out frames/

Needs the modalfold package on PYTHONPATH (build/python, see docs/python.md)."""

import argparse
import os
import sys

import modalfold


def write_obj(path, positions, faces):
    with open(path, "w", encoding="utf-8") as out:
        out.write(f"# modalfold fold_mode.py: {len(positions)} vertices, {len(faces)} faces\n")
        out.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in positions)
        out.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", help="scene file (proto3 JSON, as in examples/scenes/) or an OBJ mesh")
    parser.add_argument("--server", required=True, help="host:port of modalfoldd")
    parser.add_argument("--token-file", help="file holding the server's bearer token")
    parser.add_argument("--tls-ca", help="PEM file of CA certificates: use TLS")
    parser.add_argument("--mode", type=int, default=6, help="mode to fold (rigid modes count; default 6)")
    parser.add_argument("--max-fold-angle", type=float, default=90.0,
                        help="measured largest fold angle of the last step [deg] (default 90)")
    parser.add_argument("--steps", type=int, default=10, help="steps (default 10)")
    parser.add_argument("--out", required=True, help="folder for step_NNN.obj")
    args = parser.parse_args()

    token = None
    if args.token_file:
        with open(args.token_file, encoding="utf-8") as stream:
            token = stream.read()
    os.makedirs(args.out, exist_ok=True)
    try:
        with modalfold.Client(args.server, token=token, tls_ca=args.tls_ca) as client:
            session = client.create_session(args.scene)
            faces = session.message.scene.mesh.inline_mesh.faces
            faces = [faces[i:i + 3] for i in range(0, len(faces), 3)]
            modes = session.modes(args.mode + 1, shapes=False)
            print(f"{session.vertex_count} vertices; mode {args.mode}: eigenvalue {modes.eigenvalues[args.mode]:.6g}")
            fold = session.extrapolate(args.mode, max_fold_angle=args.max_fold_angle, steps=args.steps)
            for step in fold:
                path = os.path.join(args.out, f"step_{step.step:03d}.obj")
                write_obj(path, step.positions, faces)
                print(f"step {step.step}: c = {step.coefficient:.5g}, fold {step.max_fold_angle_deg:.1f} deg, "
                      f"energy {step.energy:.4g} J -> {path}")
            session.delete()
    except modalfold.ModalfoldError as error:
        print(f"fold_mode.py: {error}", file=sys.stderr)
        return 2
    if not fold.summary.completed:
        print(f"fold_mode.py: stopped early: {fold.summary.failure}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
