"""The model layer: the compiled evaluation core (C++, `_core`), built once per `Arm`
(`compiled.compiled_model`), and `evaluation.evaluate`, which turns states into `Evaluation`
records. Nothing here imports ROS."""
