"""The analyses of `smt.verify`, one module each, over one shared `VerifyContext`.

- `items`: the monitor set as the analyses see it (predicate and per-tag meaning, lowered once);
- `context`: the shared state (report, vacuous members, implying sets) and the guarded solver;
- `joint`: per-tag joint satisfiability, minimal unsatisfiable cores and their witnesses;
- `vacuity`: predicates no state satisfies;
- `redundancy`: monitors implied by the others on every tag of their scope;
- `repairs`: modify monitors whose repairs cannot be combined;
- `sequences`: cycles in the "must come before" order that `done(step)` atoms impose.
"""
