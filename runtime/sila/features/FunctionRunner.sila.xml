<?xml version="1.0" encoding="utf-8" ?>
<Feature SiLA2Version="1.0" FeatureVersion="1.0" MaturityLevel="Draft" Originator="org.labseq" Category="robot"
         xmlns="http://www.sila-standard.org"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://www.sila-standard.org https://gitlab.com/SiLA2/sila_base/raw/master/schema/FeatureDefinition.xsd">
  <Identifier>FunctionRunner</Identifier>
  <DisplayName>Function Runner</DisplayName>
  <Description>
    Runs the functions of labseq's script database (sequence scripts guarded by the state machine of
    attributes, REQUIRES / CHANGES) on the robot, one at a time. The same runtime loop and the same
    control lock serve labseq's JSON-RPC front end: a function started there makes this one busy.
  </Description>
  <Command>
    <Identifier>RunFunction</Identifier>
    <DisplayName>Run Function</DisplayName>
    <Description>
      Runs one function of the script database with its arguments to its end. The intermediate
      responses report the statement being run, its action, the fraction done and the estimated
      remaining time. Cancel it with the Cancel Controller, pause and resume it with the Pause Controller.
    </Description>
    <Observable>Yes</Observable>
    <Parameter>
      <Identifier>FunctionName</Identifier>
      <DisplayName>Function Name</DisplayName>
      <Description>The function to run, e.g. SampleManagement (see the property InvokableFunctions).</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Parameter>
    <Parameter>
      <Identifier>Arguments</Identifier>
      <DisplayName>Arguments</DisplayName>
      <Description>The function's arguments in the order of its parameters, as the script language writes them (e.g. "20 mm", "fridge").</Description>
      <DataType>
        <List>
          <DataType>
            <Basic>String</Basic>
          </DataType>
        </List>
      </DataType>
    </Parameter>
    <Response>
      <Identifier>Execution</Identifier>
      <DisplayName>Execution</DisplayName>
      <Description>The number of the execution in labseq's journal.</Description>
      <DataType>
        <Basic>Integer</Basic>
      </DataType>
    </Response>
    <Response>
      <Identifier>Status</Identifier>
      <DisplayName>Status</DisplayName>
      <Description>How the execution ended: finished.</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Response>
    <IntermediateResponse>
      <Identifier>Step</Identifier>
      <DisplayName>Step</DisplayName>
      <Description>The statements of the invoked function started so far (1 is the first).</Description>
      <DataType>
        <Basic>Integer</Basic>
      </DataType>
    </IntermediateResponse>
    <IntermediateResponse>
      <Identifier>Steps</Identifier>
      <DisplayName>Steps</DisplayName>
      <Description>The statements of the invoked function.</Description>
      <DataType>
        <Basic>Integer</Basic>
      </DataType>
    </IntermediateResponse>
    <IntermediateResponse>
      <Identifier>Action</Identifier>
      <DisplayName>Action</DisplayName>
      <Description>The function the current statement calls (a Table II action such as HoldTubePipette), empty for a command.</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </IntermediateResponse>
    <IntermediateResponse>
      <Identifier>Progress</Identifier>
      <DisplayName>Progress</DisplayName>
      <Description>The fraction of the statements completed, 0 to 1.</Description>
      <DataType>
        <Basic>Real</Basic>
      </DataType>
    </IntermediateResponse>
    <IntermediateResponse>
      <Identifier>RemainingTime</Identifier>
      <DisplayName>Remaining Time</DisplayName>
      <Description>The estimated time to the end in seconds; negative while no estimate is possible.</Description>
      <DataType>
        <Constrained>
          <DataType>
            <Basic>Real</Basic>
          </DataType>
          <Constraints>
            <Unit>
              <Label>s</Label>
              <Factor>1</Factor>
              <Offset>0</Offset>
              <UnitComponent>
                <SIUnit>Second</SIUnit>
                <Exponent>1</Exponent>
              </UnitComponent>
            </Unit>
          </Constraints>
        </Constrained>
      </DataType>
    </IntermediateResponse>
    <DefinedExecutionErrors>
      <Identifier>StateRefused</Identifier>
      <Identifier>CheckRefused</Identifier>
      <Identifier>DeviceFault</Identifier>
      <Identifier>Busy</Identifier>
      <Identifier>EmergencyStopLatched</Identifier>
      <Identifier>NoSuchFunction</Identifier>
      <Identifier>Aborted</Identifier>
      <Identifier>ExecutionFailed</Identifier>
    </DefinedExecutionErrors>
  </Command>
  <Property>
    <Identifier>InvokableFunctions</Identifier>
    <DisplayName>Invokable Functions</DisplayName>
    <Description>The functions of the script database with their parameters and what they require of and change in the state machine.</Description>
    <Observable>No</Observable>
    <DataType>
      <List>
        <DataType>
          <Structure>
            <Element>
              <Identifier>Name</Identifier>
              <DisplayName>Name</DisplayName>
              <Description>The function's name.</Description>
              <DataType>
                <Basic>String</Basic>
              </DataType>
            </Element>
            <Element>
              <Identifier>Parameters</Identifier>
              <DisplayName>Parameters</DisplayName>
              <Description>Its parameters, each as "name: kind" (kind: number, length, angle, time, force, torque, device, color, ...).</Description>
              <DataType>
                <List>
                  <DataType>
                    <Basic>String</Basic>
                  </DataType>
                </List>
              </DataType>
            </Element>
            <Element>
              <Identifier>Requirements</Identifier>
              <DisplayName>Requirements</DisplayName>
              <Description>What it requires, each as "attribute=value".</Description>
              <DataType>
                <List>
                  <DataType>
                    <Basic>String</Basic>
                  </DataType>
                </List>
              </DataType>
            </Element>
            <Element>
              <Identifier>Changes</Identifier>
              <DisplayName>Changes</DisplayName>
              <Description>What it changes, each as "attribute=value|value".</Description>
              <DataType>
                <List>
                  <DataType>
                    <Basic>String</Basic>
                  </DataType>
                </List>
              </DataType>
            </Element>
          </Structure>
        </DataType>
      </List>
    </DataType>
  </Property>
  <DefinedExecutionError>
    <Identifier>StateRefused</Identifier>
    <DisplayName>State Refused</DisplayName>
    <Description>The state machine refused the function: a REQUIRES did not hold. The message names the function and each attribute with its value and the required one.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>CheckRefused</Identifier>
    <DisplayName>Check Refused</DisplayName>
    <Description>The script database does not pass the checker (or its schema changed); the message gives the diagnostics.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>DeviceFault</Identifier>
    <DisplayName>Device Fault</DisplayName>
    <Description>A command of the robot failed; the message names the device, the command, the file and the line.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>Busy</Identifier>
    <DisplayName>Busy</DisplayName>
    <Description>Another function is running (one at a time, whichever front end started it); the message names it.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>EmergencyStopLatched</Identifier>
    <DisplayName>Emergency Stop Latched</DisplayName>
    <Description>The emergency stop is latched: reset it (Emergency Stop Controller) first. The message gives its reason.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>NoSuchFunction</Identifier>
    <DisplayName>No Such Function</DisplayName>
    <Description>The script database has no function of that name, or it may not be invoked by process control (an operator action).</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>Aborted</Identifier>
    <DisplayName>Aborted</DisplayName>
    <Description>The execution was cancelled or stopped by the emergency stop; the robot is stopped.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>ExecutionFailed</Identifier>
    <DisplayName>Execution Failed</DisplayName>
    <Description>The function failed for another reason (a script error, the journal); the message says where and why.</Description>
  </DefinedExecutionError>
</Feature>
