<?xml version="1.0" encoding="utf-8" ?>
<Feature SiLA2Version="1.0" FeatureVersion="1.0" MaturityLevel="Draft" Originator="org.labseq" Category="robot"
         xmlns="http://www.sila-standard.org"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://www.sila-standard.org https://gitlab.com/SiLA2/sila_base/raw/master/schema/FeatureDefinition.xsd">
  <Identifier>StateMachineService</Identifier>
  <DisplayName>State Machine Service</DisplayName>
  <Description>
    The state machine of the lab: its attributes (where the robot holds what, which doors are open) as
    the journal keeps them, the emergency stop, and the operator's override of an attribute.
  </Description>
  <Command>
    <Identifier>SetAttribute</Identifier>
    <DisplayName>Set Attribute</DisplayName>
    <Description>The operator override: sets an attribute to a value, journaled with the reason (the state machine cannot vouch for it).</Description>
    <Observable>No</Observable>
    <Parameter>
      <Identifier>Attribute</Identifier>
      <DisplayName>Attribute</DisplayName>
      <Description>The attribute's name.</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Parameter>
    <Parameter>
      <Identifier>Value</Identifier>
      <DisplayName>Value</DisplayName>
      <Description>One of the attribute's values.</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Parameter>
    <Parameter>
      <Identifier>Reason</Identifier>
      <DisplayName>Reason</DisplayName>
      <Description>Why the operator sets it (journaled).</Description>
      <DataType>
        <Basic>String</Basic>
      </DataType>
    </Parameter>
    <DefinedExecutionErrors>
      <Identifier>InvalidAttribute</Identifier>
      <Identifier>Busy</Identifier>
      <Identifier>JournalUnwritable</Identifier>
    </DefinedExecutionErrors>
  </Command>
  <Property>
    <Identifier>Attributes</Identifier>
    <DisplayName>Attributes</DisplayName>
    <Description>Every attribute with its current value ("unknown" where the journal cannot vouch for one); a new value is sent at every change.</Description>
    <Observable>Yes</Observable>
    <DataType>
      <List>
        <DataType>
          <Structure>
            <Element>
              <Identifier>Attribute</Identifier>
              <DisplayName>Attribute</DisplayName>
              <Description>The attribute's name.</Description>
              <DataType>
                <Basic>String</Basic>
              </DataType>
            </Element>
            <Element>
              <Identifier>Value</Identifier>
              <DisplayName>Value</DisplayName>
              <Description>Its value.</Description>
              <DataType>
                <Basic>String</Basic>
              </DataType>
            </Element>
          </Structure>
        </DataType>
      </List>
    </DataType>
  </Property>
  <Property>
    <Identifier>EmergencyStopLatched</Identifier>
    <DisplayName>Emergency Stop Latched</DisplayName>
    <Description>True while the emergency stop is latched (nothing runs until it is reset).</Description>
    <Observable>Yes</Observable>
    <DataType>
      <Basic>Boolean</Basic>
    </DataType>
  </Property>
  <DefinedExecutionError>
    <Identifier>InvalidAttribute</Identifier>
    <DisplayName>Invalid Attribute</DisplayName>
    <Description>No attribute of that name, or not one of its values; the message lists the known ones.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>Busy</Identifier>
    <DisplayName>Busy</DisplayName>
    <Description>A function is running: the attribute cannot be set meanwhile.</Description>
  </DefinedExecutionError>
  <DefinedExecutionError>
    <Identifier>JournalUnwritable</Identifier>
    <DisplayName>Journal Unwritable</DisplayName>
    <Description>The state journal cannot be written; nothing changed.</Description>
  </DefinedExecutionError>
</Feature>
