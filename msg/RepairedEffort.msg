# Effort commands after repair: every channel has a value, and the flags say where it came from.
Header header
string[] name          # joint names, in the model's channel order
float64[] effort       # repaired effort per joint; never NaN
bool[] observed        # true where the value arrived fresh on its input channel
bool[] imputed         # true where the value was filled by the model (or its fallback)
string model_id        # which model file produced the imputed values
