"""methods layer: ways from a demonstration and a target to a task specification.

* `world_model`: symbolic world model construction (states, verified operators, goal);
* `goal`: the default goal; `patching`: SEARCH/REPLACE patches over operator blocks;
* `adaptation`: counterfactual adaptation under an exploration budget (`budget`: Table 5);
* `specification`: `TaskSpecification` and its JSON form; `problem`: `TransferProblem`, `Method`;
* `nesycr`: the method of the paper; `no_adaptation`: the control; `registry`: methods by name;
* `synthesis`: code policy synthesis, shared by every method.
"""
