"""The crankcase loop's analyses (`swash loop`): steady states, the control characteristic by
continuation, step responses and the linear model (docs/model.md#the-crankcase-loop)."""
