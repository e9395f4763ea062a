# plugins/sampling: what a deployed robot does with a distribution over movements — draw a CMP
# several times (sampling.DrawWeights) and package the draws as candidate policies
# (sampling.MakePolicies) for an executor that chooses among them (baxter.ExecutePolicy's
# `alternatives`; docs/baxter.md, "Choosing among samples"). It links the learning and primitives
# libraries, and is a plugin of its own because a plugin's file is part of every cache key of its
# nodes (docs/framework.md, "The cache"): deployment-time sampling can change without changing the
# keys of the datasets (primitives.FitWeights) and the trainings (learning.Train*) upstream.
if(TARGET cmpflow_learning_lib AND TARGET cmpflow_primitives_lib)
  cmpflow_add_plugin(sampling SOURCES src/nodes.cpp
                     LIBS cmpflow_learning_lib cmpflow_primitives_lib cmpflow_types)
endif()
