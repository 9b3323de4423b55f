# Effort commands after repair: every channel has a value, and the flags say where it came from.
Header header          # stamp: the tick whose efforts these are (context_mode delayed publishes it one control period later)
string[] name          # joint names, in the model's channel order
float64[] effort       # repaired effort per joint; never NaN
bool[] observed        # true where the value arrived fresh on its input channel
bool[] imputed         # true where the value was filled by the model (or its fallback)
float64[] std          # per joint, the model's standard deviation of the filled value (action units), also where
                       # max_std replaced the value by its fallback; 0 where observed, and where the model gives no
                       # standard deviation (a model without uncertainty, a held model input, a row without a model pass)
string model_id        # which model file produced the imputed values
