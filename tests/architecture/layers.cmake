# The layers of the firmware (docs/architecture.md) as the include rule
# tests/architecture checks: each folder lists the stewart/<module>/ headers
# its sources may include (its own module is always allowed). A dependency
# that is not listed here is a change to the architecture, made here and in
# docs/architecture.md together.
#
# "folder (relative to the source tree)|modules it may use, comma-separated"
set(STEWART_LAYERS
  "firmware/common|"
  "firmware/model|common"
  "firmware/config|common,model"
  "firmware/estimation|common"
  "firmware/trajectory|common,model,config"
  "firmware/cueing|common,model,config"
  "firmware/control|common,model"
  "hal|common"
  # The runtime: never a backend (sim, drivers), never the composition root.
  "firmware/runtime|common,model,config,hal,control,trajectory,cueing,estimation"
  "firmware/host|common,model,config,hal,control,trajectory,cueing,runtime"
  # Backends: hal, model and the common layers, never the runtime.
  "sim_hal/include|common,model,config,hal,estimation"
  "sim_hal/src|common,model,config,hal,estimation"
  "drivers/can|common"
  "drivers/canopen|common,can"
  "drivers/drives|common,model,config,hal,estimation,can,canopen"
  "drivers/gpio|common,hal"
  # Tools on a backend: the paper's scenarios (a law on the plant, no
  # runtime), the simulated drives (the CAN peer of the master, no runtime).
  "sim_hal/scenario|common,model,config,hal,estimation,sim,control,trajectory"
  "sim_hal/drive_sim|common,model,config,hal,estimation,sim,can,canopen,drives"
  # The composition root and the programs that join the runtime to the backends.
  "firmware/stewartd|*"
  "firmware/sweep|*"
  "firmware/qualify|*"
  "firmware/stewartctl|*"
  "firmware/apps|*")
