"""first_turn_then_move: turn-in-place-then-drive goal controller for one unicycle robot."""
