"""`tfs pipeline` below the command line: the plan of the whole chain as stages (`plan`, `stages`),
the library call each stage makes (`commands`), the rates its estimates come from (`calibration`,
`estimates`), how the stages run on the cores (`schedule`), the stage-time log (`times`) and a
pipeline in its working folder from start to end (`run`)."""
