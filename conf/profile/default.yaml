# @package _global_
# The main job: minutes on two cores.
# Validates the whole composed tree when it is resolved (meansend.config.hydra_schema).
profile: ${meansend_checked:default}
