"""BC-MLP: the robomimic-style behaviour-cloning baseline (an MLP from the state to the next
action, L2 loss on normalised actions), trained on the same demonstrations and observation
as ACT.

- `model.BCConfig`, `model.BCMLP`: the hyper-parameters and the network.
- `train.train_bc`: AdamW, warm-up + cosine LR, seeded, held-out L1, loss history.
- `checkpoint`: save/load (`labguard-bcmlp/1`, torch.load(weights_only=True), size-limited).
- `runner.BCPolicy`: the step-wise policy (observation spec, normaliser, gripper latch).
"""
