#!/usr/bin/python3
"""Independent check of Artimate's FEM reference (physics::TongueFem) with FEniCSx.

Usage: compare_fenicsx.py DIR [--element taylor_hood|p2] [--tolerance 0.01] [--refine N]

Reads every DIR/*.txt written by tests/physics/fenics/physics_fem_case (format in
fem_case.cpp), builds the same tetrahedral mesh in DOLFINx, defines the same strain energy
density (physics/material.h, physics/fem.h):

    W = C10 (I1bar - 3) + C20 (I1bar - 3)^2 + kappa/2 (J - 1)^2,  I1bar = J^(-2/3) tr(F^T F)

(neo-Hookean: C20 = 0), applies the same Dirichlet conditions (a rigid displacement of each
clamped end face) and minimises it with DOLFINx's Newton solver on a locking-free
discretisation: Taylor-Hood P2-P1 in (u, p) with the perturbed-Lagrangian volumetric term
p (J - 1) - p^2 / (2 kappa), whose stationary point in p is exactly kappa/2 (J - 1)^2 (default),
or plain P2 displacement. Compares the displacements at the input nodes and exits 1 unless
max |u_artimate - u_fenics| / max |u_fenics| <= tolerance for every case.
--refine N splits the FEniCSx mesh N times (uniform refinement; the input nodes stay
vertices) to separate the discretisation error of the two solutions.
"""
import argparse
import glob
import logging
import os
import sys
import time

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx
import dolfinx.fem.petsc
import dolfinx.nls.petsc
import ufl

logging.getLogger().setLevel(logging.WARNING)  # FFCx's JIT compiler logs every build at INFO


def fail(message):
    print(f"compare_fenicsx: error: {message}", file=sys.stderr)
    sys.exit(1)


def read_case(path):
    with open(path) as f:
        tokens = f.read().split()
    pos = 0

    def take(n=1):
        nonlocal pos
        if pos + n > len(tokens):
            fail(f"{path}: truncated")
        out = tokens[pos:pos + n]
        pos += n
        return out

    def expect(word):
        got = take()[0]
        if got != word:
            fail(f"{path}: expected '{word}', found '{got}'")

    expect("artimate_fem_case")
    take()
    expect("case")
    name = take()[0]
    expect("material")
    model, c10, c20, kappa = take(4)
    expect("formulation")
    formulation = take()[0]
    expect("nodes")
    n = int(take()[0])
    nodes = np.array(take(3 * n), dtype=np.float64).reshape(n, 3)
    expect("tets")
    t = int(take()[0])
    tets = np.array(take(4 * t), dtype=np.int64).reshape(t, 4)
    expect("fixed")
    m = int(take()[0])
    fixed = np.array(take(4 * m), dtype=np.float64).reshape(m, 4)
    expect("displacement")
    if int(take()[0]) != n:
        fail(f"{path}: displacement count differs from the node count")
    u = np.array(take(3 * n), dtype=np.float64).reshape(n, 3)
    expect("end")
    if model not in ("mooney_rivlin", "neo_hookean"):
        fail(f"{path}: unknown material model '{model}'")
    if tets.min() < 0 or tets.max() >= n:
        fail(f"{path}: tet index out of range")
    return dict(name=name, model=model, c10=float(c10), c20=float(c20), kappa=float(kappa),
                formulation=formulation, nodes=nodes, tets=tets,
                fixed_nodes=fixed[:, 0].astype(np.int64), fixed_u=fixed[:, 1:], u=u)


def end_faces(case):
    """The Dirichlet set as (x-plane, displacement) pairs; fails unless the fixed nodes are
    exactly the nodes on the planes x = min and x = max, each moved by one vector."""
    x = case["nodes"][:, 0]
    span = x.max() - x.min()
    faces = []
    covered = np.zeros(len(x), dtype=bool)
    for plane in (x.min(), x.max()):
        on_plane = np.abs(x - plane) < 1e-9 * span
        sel = np.abs(x[case["fixed_nodes"]] - plane) < 1e-9 * span
        if sel.sum() != on_plane.sum():
            fail(f"case {case['name']}: the fixed nodes are not the whole face x = {plane}")
        d = case["fixed_u"][sel]
        if np.abs(d - d[0]).max() > 1e-12 * (1 + np.abs(d).max()):
            fail(f"case {case['name']}: the face x = {plane} is not moved by one vector")
        faces.append((plane, d[0].copy()))
        covered |= on_plane
    if covered.sum() != len(case["fixed_nodes"]):
        fail(f"case {case['name']}: fixed nodes off the end faces are not supported")
    return faces, span


def solve_fenicsx(case, element, refine, steps):
    comm = MPI.COMM_WORLD
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.tetrahedron, 1))
    msh = dolfinx.mesh.create_mesh(comm, case["tets"], case["nodes"], domain)
    # DOLFINx reorders the geometry nodes; input_global_indices maps them back to the file's.
    input_index = np.asarray(msh.geometry.input_global_indices, dtype=np.int64)
    if np.abs(msh.geometry.x[:, :3] - case["nodes"][input_index]).max() > 0:
        fail("geometry nodes do not match the input nodes through input_global_indices")
    coarse = msh
    for _ in range(refine):
        msh.topology.create_entities(1)
        msh = dolfinx.mesh.refine(msh)

    cell = msh.ufl_cell()
    v2 = ufl.VectorElement("Lagrange", cell, 2)
    if element == "taylor_hood":
        space = dolfinx.fem.FunctionSpace(msh, ufl.MixedElement([v2, ufl.FiniteElement("Lagrange", cell, 1)]))
        w = dolfinx.fem.Function(space)
        u, p = ufl.split(w)
        vspace = space.sub(0)
    else:
        space = dolfinx.fem.FunctionSpace(msh, v2)
        w = dolfinx.fem.Function(space)
        u = w
        vspace = space
    collapsed = vspace.collapse()[0] if element == "taylor_hood" else space

    c10 = dolfinx.fem.Constant(msh, PETSc.ScalarType(case["c10"]))
    c20 = dolfinx.fem.Constant(msh, PETSc.ScalarType(case["c20"] if case["model"] == "mooney_rivlin" else 0.0))
    kappa = dolfinx.fem.Constant(msh, PETSc.ScalarType(case["kappa"]))
    F = ufl.Identity(3) + ufl.grad(u)
    J = ufl.det(F)
    i1bar = J ** (-2.0 / 3.0) * ufl.tr(F.T * F)
    w_iso = c10 * (i1bar - 3) + c20 * (i1bar - 3) ** 2
    if element == "taylor_hood":
        w_vol = p * (J - 1) - p * p / (2 * kappa)
    else:
        w_vol = kappa / 2 * (J - 1) ** 2
    dx = ufl.Measure("dx", domain=msh, metadata={"quadrature_degree": 4})
    energy = (w_iso + w_vol) * dx
    residual = ufl.derivative(energy, w, ufl.TestFunction(space))
    jacobian = ufl.derivative(residual, w, ufl.TrialFunction(space))

    faces, span = end_faces(case)
    bcs, bc_functions = [], []
    for plane, d in faces:
        g = dolfinx.fem.Function(collapsed)
        marker = lambda x, plane=plane: np.abs(x[0] - plane) < 1e-9 * span
        if element == "taylor_hood":
            dofs = dolfinx.fem.locate_dofs_geometrical((vspace, collapsed), marker)
            bcs.append(dolfinx.fem.dirichletbc(g, dofs, vspace))
        else:
            bcs.append(dolfinx.fem.dirichletbc(g, dolfinx.fem.locate_dofs_geometrical(space, marker)))
        bc_functions.append((g, d))

    problem = dolfinx.fem.petsc.NonlinearProblem(residual, w, bcs, J=jacobian)
    solver = dolfinx.nls.petsc.NewtonSolver(comm, problem)
    solver.convergence_criterion = "incremental"
    solver.rtol = 1e-10
    solver.atol = 1e-14
    solver.max_it = 50
    solver.report = False
    ksp = solver.krylov_solver
    opts = PETSc.Options()
    prefix = ksp.getOptionsPrefix()
    opts[f"{prefix}ksp_type"] = "preonly"
    opts[f"{prefix}pc_type"] = "lu"
    opts[f"{prefix}pc_factor_mat_solver_type"] = "mumps"
    ksp.setFromOptions()

    iterations = 0
    for step in range(1, steps + 1):
        for g, d in bc_functions:
            s = step / steps
            g.interpolate(lambda x, d=d, s=s: np.outer(s * d, np.ones(x.shape[1])))
        n, converged = solver.solve(w)
        if not converged:
            fail(f"case {case['name']}: FEniCSx Newton did not converge at load step {step}/{steps}")
        iterations += n
    w.x.scatter_forward()
    uh = w.sub(0).collapse() if element == "taylor_hood" else w

    # Vertex values: interpolate into P1 on the coarse (input) mesh's vertices. P2 holds point
    # values at vertices, so this is exact; on a refined mesh, evaluate at the input nodes.
    v1 = dolfinx.fem.FunctionSpace(coarse, ufl.VectorElement("Lagrange", ufl.tetrahedron, 1))
    if refine == 0:
        u1 = dolfinx.fem.Function(v1)
        u1.interpolate(uh)
        values = u1.x.array.reshape(-1, 3)
        # P1 dofs and geometry nodes of one cell come in the same local (vertex) order.
        cell_dofs = v1.dofmap.list.array.reshape(-1, 4)
        cell_geom = coarse.geometry.dofmap.array.reshape(-1, 4)
        out = np.full((len(case["nodes"]), 3), np.nan)
        out[input_index[cell_geom.ravel()]] = values[cell_dofs.ravel()]
    else:
        points = case["nodes"]
        tree = dolfinx.geometry.BoundingBoxTree(msh, msh.topology.dim)
        candidates = dolfinx.geometry.compute_collisions(tree, points)
        cells = dolfinx.geometry.compute_colliding_cells(msh, candidates, points)
        first = np.array([cells.links(i)[0] for i in range(len(points))], dtype=np.int32)
        out = uh.eval(points, first)
    if np.isnan(out).any():
        fail("some input nodes got no FEniCSx value")
    return out, iterations, space.dofmap.index_map.size_global * space.dofmap.index_map_bs


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dir")
    parser.add_argument("--element", choices=("taylor_hood", "p2"), default="taylor_hood")
    parser.add_argument("--tolerance", type=float, default=0.01)
    parser.add_argument("--refine", type=int, default=0)
    parser.add_argument("--steps", type=int, default=4, help="load steps of the FEniCSx solve")
    args = parser.parse_args()
    paths = sorted(glob.glob(os.path.join(args.dir, "*.txt")))
    if not paths:
        fail(f"{args.dir}: no case files (*.txt)")
    print(f"dolfinx {dolfinx.__version__}, element {args.element}, refine {args.refine}")
    worst = 0.0
    for path in paths:
        case = read_case(path)
        start = time.time()
        u_fe, iterations, ndofs = solve_fenicsx(case, args.element, args.refine, args.steps)
        u_ours = case["u"]
        scale = np.linalg.norm(u_fe, axis=1).max()
        diff = np.linalg.norm(u_ours - u_fe, axis=1)
        rel = diff.max() / scale
        worst = max(worst, rel)
        at = diff.argmax()
        print(f"{case['name']} ({case['formulation']}, {len(case['nodes'])} nodes, {len(case['tets'])} tets; "
              f"FEniCSx {ndofs} dofs, {iterations} Newton iterations, {time.time() - start:.1f} s): "
              f"max |u_artimate - u_fenicsx| = {diff.max() * 1e3:.4f} mm at node {at} "
              f"{np.array2string(case['nodes'][at] * 1e3, precision=2)} mm, "
              f"max |u_fenicsx| = {scale * 1e3:.4f} mm, ratio {100 * rel:.3f} % "
              f"(RMS {100 * np.sqrt((diff ** 2).mean()) / scale:.3f} %)")
        if rel > args.tolerance:
            print(f"compare_fenicsx: FAIL: case {case['name']}: displacements differ by {100 * rel:.3f} % "
                  f"of the largest displacement, over the bound {100 * args.tolerance:.3g} %", file=sys.stderr)
    if worst > args.tolerance:
        sys.exit(1)
    print(f"compare_fenicsx: OK: worst {100 * worst:.3f} % <= {100 * args.tolerance:.3g} %")


if __name__ == "__main__":
    main()
