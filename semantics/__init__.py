"""LabGuard semantics: what an action and a lab state are, and what a spec means.

The layer both the runtime (`shield`) and the verifier (`smt`) stand on: semantic actions
(`semantics.action`), the lab state and its interchange form (`semantics.state`,
`semantics.state_io`, `semantics.state_checks`), the effect model (`semantics.effects`) and
the term environment a predicate is evaluated in (`semantics.env`). It imports only `ir`.
"""
