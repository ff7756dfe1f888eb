<?xml version="1.0" encoding="utf-8" ?>
<Feature SiLA2Version="1.0" FeatureVersion="1.0" MaturityLevel="Draft" Originator="org.labseq" Category="robot"
         xmlns="http://www.sila-standard.org"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://www.sila-standard.org https://gitlab.com/SiLA2/sila_base/raw/master/schema/FeatureDefinition.xsd">
  <Identifier>EmergencyStopController</Identifier>
  <DisplayName>Emergency Stop Controller</DisplayName>
  <Description>
    The emergency stop: halts the robot before its next control tick, aborts what runs and latches
    until it is reset. Any client may press it, without the lock; resetting it needs the lock.
  </Description>
  <Command>
    <Identifier>EmergencyStop</Identifier>
    <DisplayName>Emergency Stop</DisplayName>
    <Description>Stops the robot at once and latches the stop (journaled with the reason). Not lock protected.</Description>
    <Observable>No</Observable>
    <Parameter>
      <Identifier>Reason</Identifier>
      <DisplayName>Reason</DisplayName>
      <Description>Why (journaled); may be empty.</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Parameter>
  </Command>
  <Command>
    <Identifier>ResetEmergencyStop</Identifier>
    <DisplayName>Reset Emergency Stop</DisplayName>
    <Description>Clears the latched emergency stop so that functions may run again.</Description>
    <Observable>No</Observable>
  </Command>
</Feature>
